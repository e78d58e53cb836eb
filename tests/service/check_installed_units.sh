#!/bin/sh
# The installed service files: `cmake --install --prefix /usr` into a scratch root, then
#  - every file is where the units and tools expect it, ExecStart= names the installed daemon;
#  - `systemd-analyze verify` of both units prints nothing and succeeds;
#  - `systemd-analyze security --offline=true` scores imucald.service at most 1.5;
#  - systemd-sysusers creates the account from the installed sysusers.d file (in the root);
#  - the udev rules are well formed.
# Usage: check_installed_units.sh CMAKE BUILD_DIR UNITDIR SYSUSERSDIR UDEVRULESDIR
# Exit 77 (skipped) when systemd-analyze is not installed.
set -eu
cmake=$1 build=$2 unitdir=$3 sysusersdir=$4 udevrulesdir=$5
max_exposure=1.5

command -v systemd-analyze >/dev/null 2>&1 || { echo "systemd-analyze not installed"; exit 77; }

root=$(mktemp -d "${TMPDIR:-/tmp}/imucald-install.XXXXXX")
trap 'rm -rf "$root"' EXIT INT TERM
fail() { echo "FAIL: $*" >&2; exit 1; }

DESTDIR="$root" "$cmake" --install "$build" --prefix /usr >"$root.log" 2>&1 ||
  { cat "$root.log" >&2; rm -f "$root.log"; fail "cmake --install"; }
rm -f "$root.log"

for f in /usr/bin/imucald /usr/bin/imucalctl /usr/bin/imucal; do
  [ -x "$root$f" ] || fail "$f is not installed"
done
for f in "$unitdir/imucald.service" "$unitdir/imucald.socket" "$sysusersdir/imucald.conf" \
         "$udevrulesdir/70-imucald.rules" /etc/imucald/imucald.json \
         /usr/share/doc/imucald/README.systemd.md; do
  [ -f "$root$f" ] || fail "$f is not installed"
done
exec_start=$(sed -n 's/^ExecStart=\([^ ]*\).*/\1/p' "$root$unitdir/imucald.service")
[ "$exec_start" = /usr/bin/imucald ] || fail "ExecStart= names '$exec_start'"
grep -q '^ExecStart=/usr/bin/imucald --config /etc/imucald/imucald.json$' \
  "$root$unitdir/imucald.service" || fail "ExecStart= does not read /etc/imucald/imucald.json"
grep -q '^FileDescriptorName=unix$' "$root$unitdir/imucald.socket" || fail "socket fd name"
# the largest socket.max_clients the configuration accepts (4096) must fit the descriptor limit
nofile=$(sed -n 's/^LimitNOFILE=\([0-9]*\)$/\1/p' "$root$unitdir/imucald.service")
[ -n "$nofile" ] && [ "$nofile" -ge $((4096 + 256)) ] || fail "LimitNOFILE='$nofile' below 4096 clients and the daemon's own"
grep -q '^ListenStream=/run/imucald/imucald.sock$' "$root$unitdir/imucald.socket" ||
  fail "socket path"

# verify resolves the manager's own units (sysinit.target, …) inside the root as well.
mkdir -p "$root$unitdir"
if [ -d "$unitdir" ]; then
  cp -Rn "$unitdir/." "$root$unitdir/" 2>/dev/null || true
fi
# ExecReload= runs the system's kill(1), which is not part of this package.
mkdir -p "$root/bin"
[ -x /bin/kill ] && cp /bin/kill "$root/bin/kill"
[ -f "$root$unitdir/sysinit.target" ] ||
  printf '[Unit]\nDescription=System Initialization\n' >"$root$unitdir/sysinit.target"

out=$(systemd-analyze verify --root="$root" imucald.service imucald.socket 2>&1) ||
  fail "systemd-analyze verify: $out"
[ -z "$out" ] || fail "systemd-analyze verify is not clean: $out"
echo "verify: clean"

report=$(systemd-analyze security --offline=true --root="$root" imucald.service 2>&1) ||
  fail "systemd-analyze security: $report"
exposure=$(printf '%s\n' "$report" |
  sed -n 's/.*Overall exposure level for imucald\.service: \([0-9.]*\).*/\1/p')
[ -n "$exposure" ] || fail "no exposure level in: $report"
echo "security: exposure $exposure (at most $max_exposure)"
awk -v e="$exposure" -v m="$max_exposure" 'BEGIN { exit !(e <= m) }' ||
  { printf '%s\n' "$report" | grep '✗' >&2; fail "exposure $exposure > $max_exposure"; }

# The account, created in the root as the postinst does on a real system.
if command -v systemd-sysusers >/dev/null 2>&1; then
  mkdir -p "$root/etc"
  systemd-sysusers --root="$root" imucald.conf >/dev/null 2>&1 || fail "systemd-sysusers"
  grep -q '^imucald:x:[0-9]*:[0-9]*:[^:]*:/var/lib/imucald:/usr/sbin/nologin$' "$root/etc/passwd" ||
    fail "no imucald account in: $(cat "$root/etc/passwd")"
  grep -q '^imucald:x:[0-9]*:' "$root/etc/group" || fail "no imucald group"
  echo "sysusers: $(grep '^imucald:' "$root/etc/passwd")"
fi

# udev rules: every rule is a comma-separated list of KEY op "value" (udev(7)), the group the
# rules hand out is the service's, and ModemManager is told off the flight controllers.
awk '
  /^[ \t]*(#|$)/ { next }
  {
    line = $0
    while (length(line) > 0) {
      if (!match(line, /^[A-Z_]+(\{[A-Za-z0-9_]+\})?(==|!=|\+=|-=|:=|=)"[^"]*"/)) {
        printf "%s:%d: cannot parse: %s\n", FILENAME, FNR, line; bad = 1; break
      }
      line = substr(line, RLENGTH + 1)
      sub(/^, */, "", line)
    }
  }
  END { exit bad }' "$root$udevrulesdir/70-imucald.rules" \
    "$root/usr/share/doc/imucald/examples/71-imucald-usb-serial.rules" \
    "$root/usr/share/doc/imucald/examples/72-imucald-start-on-plug.rules" || fail "udev rules"
grep -q 'GROUP="imucald"' "$root$udevrulesdir/70-imucald.rules" || fail "hidraw group"
for id in '"26ac", ATTRS{idProduct}=="0011"' '"2dae", ATTRS{idProduct}=="1016"' \
          '"1209", ATTRS{idProduct}=="5741"'; do
  grep "$id" "$root$udevrulesdir/70-imucald.rules" | grep -q 'ENV{ID_MM_DEVICE_IGNORE}="1"' ||
    fail "ModemManager not kept off $id"
done
echo "udev rules: well formed"
