#!/bin/sh
# The Debian package: built with cpack, then
#  - its control data: name, architecture, library dependencies from dpkg-shlibdeps, the
#    conffile list, and maintainer scripts that are executable and parse (`sh -n`);
#  - its contents, extracted into a scratch root: every file where the units expect it;
#  - `dpkg --root --unpack` into a scratch dpkg database (as root, or under fakeroot);
#  - the maintainer scripts, run against stubs of the tools they call, do the steps Debian
#    policy asks for (account, enable, mask on remove, purge), all inside the scratch root;
#  - the client library: the README's examples (examples/), the C++ one built against the
#    package alone (its headers, static libraries and pkg-config file), the Python one with the
#    package's module, each ask a daemon of this build for a calibration.
# Usage: check_deb_package.sh CPACK BUILD_DIR UNITDIR SYSUSERSDIR UDEVRULESDIR SOURCE_DIR
# Exit 77 (skipped) when dpkg-deb is not installed.
set -eu
cpack=$1 build=$2 unitdir=$3 sysusersdir=$4 udevrulesdir=$5 source=$6

command -v dpkg-deb >/dev/null 2>&1 || { echo "dpkg-deb not installed"; exit 77; }

work=$(mktemp -d "${TMPDIR:-/tmp}/imucald-deb.XXXXXX")
trap 'rm -rf "$work"' EXIT INT TERM
fail() { echo "FAIL: $*" >&2; exit 1; }

"$cpack" -G DEB --config "$build/CPackConfig.cmake" -B "$work/cpack" \
  -D CPACK_OUTPUT_FILE_PREFIX="$work/out" >"$work/cpack.log" 2>&1 ||
  { cat "$work/cpack.log" >&2; fail "cpack -G DEB"; }
deb=$(ls "$work"/out/*.deb)
echo "package: $(basename "$deb") ($(wc -c <"$deb") bytes)"

# Control data
field() { dpkg-deb --field "$deb" "$1"; }
[ "$(field Package)" = imucald ] || fail "Package: $(field Package)"
if command -v dpkg >/dev/null 2>&1; then
  [ "$(field Architecture)" = "$(dpkg --print-architecture)" ] || fail "Architecture"
fi
depends=$(field Depends)
echo "Depends: $depends"
for dep in libc6 libstdc++6 libsystemd0 'systemd | systemd-standalone-sysusers' procps; do
  case ", $depends," in *", $dep"[\ ,]*) ;; *) fail "Depends lacks $dep" ;; esac
done
mkdir "$work/control"
dpkg-deb --control "$deb" "$work/control"
[ "$(cat "$work/control/conffiles")" = /etc/imucald/imucald.json ] ||
  fail "conffiles: $(cat "$work/control/conffiles")"
for script in postinst prerm postrm; do
  [ -x "$work/control/$script" ] || fail "$script missing or not executable"
  sh -n "$work/control/$script" || fail "$script does not parse"
done

# Contents
root="$work/root"
dpkg-deb --extract "$deb" "$root"
for f in /usr/bin/imucald /usr/bin/imucalctl /usr/bin/imucal; do
  [ -x "$root$f" ] || fail "$f is not in the package"
done
for f in "$unitdir/imucald.service" "$unitdir/imucald.socket" "$sysusersdir/imucald.conf" \
         "$udevrulesdir/70-imucald.rules" /etc/imucald/imucald.json \
         /usr/share/doc/imucald/README.systemd.md \
         /usr/share/doc/imucald/examples/71-imucald-usb-serial.rules \
         /usr/share/doc/imucald/examples/72-imucald-start-on-plug.rules \
         /usr/share/doc/imucald/examples/tcp.conf; do
  [ -f "$root$f" ] || fail "$f is not in the package"
done
while read -r conffile; do
  [ -f "$root$conffile" ] || fail "conffile $conffile is not in the package"
done <"$work/control/conffiles"
exec_start=$(sed -n 's/^ExecStart=\([^ ]*\).*/\1/p' "$root$unitdir/imucald.service")
[ -x "$root$exec_start" ] || fail "ExecStart= names $exec_start, which is not in the package"
# Stripped programs: no debug sections travel in the package.
if command -v readelf >/dev/null 2>&1; then
  ! readelf -S "$root/usr/bin/imucald" | grep -q '\.debug_info' || fail "imucald is not stripped"
fi
echo "contents: $(dpkg-deb --contents "$deb" | wc -l) entries, all in place"

# The client library, used as another program would: nothing from the source tree but the
# example itself.
pc=$(find "$root" -name imucal-client.pc)
[ -n "$pc" ] || fail "imucal-client.pc is not in the package"
[ -n "$(find "$root" -path '*/cmake/imucal/imucalConfig.cmake')" ] || fail "no CMake package config"
python_module=$(find "$root" -name imucal_client.py)
[ -n "$python_module" ] || fail "the Python module is not in the package"
flags=$(PKG_CONFIG_PATH=$(dirname "$pc") pkg-config --cflags --libs imucal-client) ||
  fail "pkg-config imucal-client"
case "$flags" in *"$root"*) ;; *) fail "pkg-config points outside the package: $flags" ;; esac
# shellcheck disable=SC2086  # the flags are words
c++ -std=c++20 "$source/examples/client_calibration.cpp" $flags -o "$work/client_example" ||
  fail "the example client does not build against the package"
daemon_dir="$work/daemon"
mkdir "$daemon_dir"
"$build/tools/imucal/imucal" sim static --duration-s 5 -o "$daemon_dir/rest.csv" 2>/dev/null
printf '{"socket": {"path": "%s"}, "state_dir": "%s", "devices": [{"name": "imu0", "transport": "replay", "path": "%s", "loop": true}]}\n' \
  "$daemon_dir/imucald.sock" "$daemon_dir/state" "$daemon_dir/rest.csv" >"$daemon_dir/imucald.json"
"$build/src/imucald/imucald" --config "$daemon_dir/imucald.json" 2>"$daemon_dir/log" &
daemon_pid=$!
answered=""
for _ in $(seq 200); do  # a bound on a failing start, not a timing
  if "$work/client_example" "$daemon_dir/imucald.sock" imu0 >"$daemon_dir/out" 2>&1; then
    answered=yes
    break
  fi
  sleep 0.05
done
python_answer=$(PYTHONPATH=$(dirname "$python_module") \
  python3 "$source/examples/client_watch.py" "$daemon_dir/imucald.sock" imu0 1 2>&1) || true
kill "$daemon_pid"
wait "$daemon_pid" || true
[ -n "$answered" ] || fail "the example client got no calibration: $(cat "$daemon_dir/out" "$daemon_dir/log")"
grep -q '^x: scale ' "$daemon_dir/out" || fail "the example client printed: $(cat "$daemon_dir/out")"
case "$python_answer" in "now: ["*"scale ["*) ;; *) fail "the Python example printed: $python_answer" ;; esac
echo "client library: the C++ example built against the package and the Python one read imu0"
# Every shared library the programs load comes from a package the package depends on.
if command -v readelf >/dev/null 2>&1 && command -v dpkg-shlibdeps >/dev/null 2>&1; then
  for program in "$root"/usr/bin/*; do
    for soname in $(readelf -d "$program" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'); do
      library=$(ldconfig -p | awk -v s="$soname" '$1 == s { print $NF; exit }')
      [ -n "$library" ] || fail "$(basename "$program") needs $soname, not found on this system"
      owner=$(dpkg -S "$library" 2>/dev/null || dpkg -S "$(readlink -f "$library")" 2>/dev/null) ||
        fail "no package owns $library"
      owner=${owner%%:*}
      # The package itself, or a name it provides (libspdlog1.10 provides libspdlog1.10-fmt9).
      names="$owner $(dpkg-query -W -f='${Provides}' "$owner" | sed 's/([^)]*)//g; s/,/ /g')"
      found=""
      for name in $names; do
        case ", $depends," in *", $name"[\ ,]*) found=$name ;; esac
      done
      [ -n "$found" ] || fail "$soname ($names) is not in Depends"
    done
  done
  echo "shared libraries: every one comes from a package in Depends"
fi

# dpkg itself, into a scratch database (unpack only: configuring runs scripts in a chroot).
as_root=""
[ "$(id -u)" -eq 0 ] || as_root=$(command -v fakeroot || true)
if command -v dpkg >/dev/null 2>&1 && { [ "$(id -u)" -eq 0 ] || [ -n "$as_root" ]; }; then
  db="$work/dpkgroot"
  mkdir -p "$db/var/lib/dpkg/info" "$db/var/lib/dpkg/updates" "$db/var/lib/dpkg/triggers"
  : >"$db/var/lib/dpkg/status"
  : >"$db/var/lib/dpkg/available"
  $as_root dpkg --root="$db" --log=/dev/null --force-depends --force-not-root \
    --unpack "$deb" >"$work/dpkg.log" 2>&1 || { cat "$work/dpkg.log" >&2; fail "dpkg --unpack"; }
  dpkg --root="$db" --log=/dev/null -s imucald | grep -q '^Status: install ok unpacked$' ||
    fail "dpkg status: $(dpkg --root="$db" -s imucald 2>&1)"
  dpkg --root="$db" -L imucald | grep -qx "$unitdir/imucald.service" || fail "dpkg -L"
  grep -qx /etc/imucald/imucald.json "$db/var/lib/dpkg/info/imucald.conffiles" ||
    fail "dpkg does not know the conffile"
  [ -x "$db/usr/bin/imucald" ] || fail "dpkg did not unpack /usr/bin/imucald"
  echo "dpkg --root: unpacked, conffile registered"
else
  echo "dpkg --root: skipped (needs root or fakeroot)"
fi

# Maintainer scripts against stubs. PATH holds only the stubs (and rm), so no step can reach
# the system's tools; DPKG_ROOT keeps every file operation inside the scratch root.
stubs="$work/stubs"
calls="$work/calls"
mkdir "$stubs"
for tool in systemd-sysusers udevadm deb-systemd-helper deb-systemd-invoke systemctl; do
  printf '#!/bin/sh\necho "%s $*" >>"%s"\nexit 0\n' "$tool" "$calls" >"$stubs/$tool"
  chmod 755 "$stubs/$tool"
done
ln -s "$(command -v rm)" "$stubs/rm"
run() {
  script=$1
  shift
  env -i PATH="$stubs" DPKG_ROOT="$root" /bin/sh "$work/control/$script" "$@"
}
expect_call() { grep -qxF "$1" "$calls" || fail "$2: no call '$1' in: $(cat "$calls")"; }

: >"$calls"
run postinst configure || fail "postinst configure exited $?"
expect_call "systemd-sysusers --root=$root imucald.conf" "postinst"
expect_call "deb-systemd-helper enable imucald.service" "postinst"
expect_call "deb-systemd-helper enable imucald.socket" "postinst"
! grep -q '^udevadm\|^systemctl\|^deb-systemd-invoke' "$calls" ||
  fail "postinst touched the running system under DPKG_ROOT: $(cat "$calls")"

: >"$calls"
run prerm remove || fail "prerm remove exited $?"
run postrm remove || fail "postrm remove exited $?"
expect_call "deb-systemd-helper mask imucald.service" "postrm remove"
expect_call "deb-systemd-helper mask imucald.socket" "postrm remove"

: >"$calls"
mkdir -p "$root/var/lib/imucald"
echo '{}' >"$root/var/lib/imucald/imu0.json"
run postrm purge || fail "postrm purge exited $?"
expect_call "deb-systemd-helper purge imucald.service" "postrm purge"
expect_call "deb-systemd-helper unmask imucald.socket" "postrm purge"
[ ! -e "$root/var/lib/imucald" ] || fail "postrm purge left the state directory"
echo "maintainer scripts: account, enable, mask, purge as expected"
