#!/bin/sh
# The Debian package: built with cpack, then
#  - its control data: name, architecture, library dependencies from dpkg-shlibdeps, the
#    conffile list, and maintainer scripts that are executable and parse (`sh -n`);
#  - its contents, extracted into a scratch root: every file where the units expect it;
#  - `dpkg --root --unpack` into a scratch dpkg database (as root, or under fakeroot);
#  - the maintainer scripts, run against stubs of the tools they call, do the steps Debian
#    policy asks for (account, enable, mask on remove, purge), all inside the scratch root.
# Usage: check_deb_package.sh CPACK BUILD_DIR UNITDIR SYSUSERSDIR UDEVRULESDIR
# Exit 77 (skipped) when dpkg-deb is not installed.
set -eu
cpack=$1 build=$2 unitdir=$3 sysusersdir=$4 udevrulesdir=$5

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
