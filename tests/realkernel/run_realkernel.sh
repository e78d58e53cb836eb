#!/usr/bin/env bash
# The real-kernel tests (docs/real_kernel_tests.md): boots Debian's kernel under qemu once and
# runs tests/realkernel/scenarios.py in it against the build's imucald.
#   tests/realkernel/run_realkernel.sh BUILD_DIR
# The kernel and the initramfs are cached in BUILD_DIR/realkernel-cache (tools/realkernel/
# prepare.sh); each run's files are in BUILD_DIR/realkernel (the guest's console in
# guest-console.log, the daemon's log in imucald.log, the figures in results.json).
# Exit codes: 0 pass; 77 skipped, only where qemu cannot start (the reason is printed);
# anything else fails.
set -euo pipefail

[ $# -eq 1 ] || { echo "usage: tests/realkernel/run_realkernel.sh BUILD_DIR" >&2; exit 2; }
here="$(cd "$(dirname "$0")" && pwd)"
source_dir="$(cd "$here/../.." && pwd)"
build="$(cd "$1" && pwd)"
# Debian's interpreter: the scenarios run in the guest on the host's own files
python=/usr/bin/python3
[ -x "$python" ] || { echo "realkernel: $python is missing (package python3)"; exit 1; }

if ! command -v qemu-system-x86_64 >/dev/null; then
  echo "realkernel: SKIP: qemu-system-x86_64 is not installed (package qemu-system-x86)"
  exit 77
fi

elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", b - a }'; }
started=$EPOCHREALTIME
mapfile -t images < <("$source_dir/tools/realkernel/prepare.sh" "$build/realkernel-cache")
[ ${#images[@]} -eq 2 ] || { echo "realkernel: tools/realkernel/prepare.sh printed ${images[*]}"; exit 1; }
prepared=$EPOCHREALTIME

work="$build/realkernel"
rm -rf "$work"
mkdir -p "$work"
"$python" "$here/scenarios.py" prepare "$build" "$work"
simulated=$EPOCHREALTIME

status=0
"$source_dir/tools/realkernel/run.sh" --timeout 420 "${images[0]}" "${images[1]}" "$work" -- \
  "$python" "$here/scenarios.py" guest "$build" "$work" || status=$?
finished=$EPOCHREALTIME
printf 'realkernel: kernel and initramfs %s s, captures %s s, guest %s s (boot to the command %s s)\n' \
  "$(elapsed "$started" "$prepared")" "$(elapsed "$prepared" "$simulated")" \
  "$(elapsed "$simulated" "$finished")" \
  "$(sed -n 's/^init: guest ready after \([0-9.]*\) s.*/\1/p' "$work/guest-console.log" 2>/dev/null | head -1)"
if [ "$status" -eq 125 ]; then
  echo "realkernel: SKIP: qemu could not start (see above)"
  exit 77
fi
exit "$status"
