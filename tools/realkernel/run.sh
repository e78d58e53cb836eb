#!/usr/bin/env bash
# Boots a kernel and initramfs from tools/realkernel/prepare.sh under qemu (TCG, no KVM), runs
# a command in the guest, chrooted into the host's root shared read-only over 9p with DIR
# writable (tools/realkernel/init), and exits with the command's exit status.
#   tools/realkernel/run.sh [--timeout S] [--memory MB] KERNEL INITRAMFS DIR -- COMMAND [ARG...]
# DIR is an existing host directory outside /proc, /sys and /dev, without blanks: the only host
# directory the guest can write to (besides it has its own /run, /tmp and /dev). It receives
# guest-command, guest-console.log (the serial console: the kernel's and the command's output),
# guest-dmesg.txt and guest-exit-status. The console is copied to stdout when the guest is done.
# Exit codes: the command's; 124 the guest did not power off within --timeout (default 600 s);
# 125 qemu could not start (missing, or it exited before the kernel wrote anything);
# 126 the guest powered off without a status (init failed: see its "init:" line).
set -euo pipefail

timeout_s=600
memory_mb=1024
while [ $# -gt 0 ]; do
  case "$1" in
    --timeout) timeout_s="$2"; shift 2 ;;
    --memory) memory_mb="$2"; shift 2 ;;
    *) break ;;
  esac
done
if [ $# -lt 5 ] || [ "$4" != "--" ]; then
  echo "usage: tools/realkernel/run.sh [--timeout S] [--memory MB] KERNEL INITRAMFS DIR --" \
    "COMMAND [ARG...]" >&2
  exit 2
fi
kernel="$1"
initramfs="$2"
dir="$(cd "$3" && pwd)"
shift 4
case "$dir" in
  *[[:space:]]*) echo "run.sh: $dir: the guest's directory must not contain blanks" >&2; exit 2 ;;
  /|/proc|/proc/*|/sys|/sys/*|/dev|/dev/*|/run|/tmp)
    echo "run.sh: $dir: the guest mounts its own file systems there" >&2; exit 2 ;;
esac

qemu="qemu-system-x86_64"
if ! command -v "$qemu" >/dev/null; then
  echo "run.sh: $qemu is not installed (package qemu-system-x86)"
  exit 125
fi

rm -f "$dir/guest-exit-status" "$dir/guest-console.log" "$dir/guest-dmesg.txt"
{
  echo "# written by tools/realkernel/run.sh; run in the guest by tools/realkernel/init"
  echo "export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin HOME=/root LC_ALL=C.UTF-8"
  echo "export PYTHONDONTWRITEBYTECODE=1"
  printf 'cd %q 2>/dev/null || cd %q\n' "$PWD" "$dir"
  printf 'exec'
  printf ' %q' "$@"
  printf '\n'
} >"$dir/guest-command"

# TCG: /dev/kvm is not relied upon (it may be missing, or present but unusable). The guest's
# clock is the host's: while qemu waits for a CPU, whatever runs in the guest falls behind and
# catches up in a burst. As root, qemu runs ahead of the host's ordinary processes.
priority=()
[ "$(id -u)" -eq 0 ] && priority=(nice -n -10)
status=0
timeout --kill-after=10 "$timeout_s" "${priority[@]}" "$qemu" \
  -nodefaults -no-user-config -machine q35 -accel tcg -cpu max -smp 1 -m "$memory_mb" \
  -display none -monitor none -serial "file:$dir/guest-console.log" -no-reboot \
  -kernel "$kernel" -initrd "$initramfs" \
  -append "console=ttyS0 loglevel=4 panic=-1 imucal.dir=$dir" \
  -fsdev "local,id=hostroot,path=/,security_model=none,multidevs=remap,readonly=on" \
  -device "virtio-9p-pci,fsdev=hostroot,mount_tag=hostroot" \
  -fsdev "local,id=hostdir,path=$dir,security_model=none" \
  -device "virtio-9p-pci,fsdev=hostdir,mount_tag=hostdir" \
  2>"$dir/qemu-stderr.txt" || status=$?
[ -f "$dir/guest-console.log" ] && tr -d '\r' <"$dir/guest-console.log"

if [ "$status" -eq 124 ] || [ "$status" -eq 137 ]; then
  echo "run.sh: the guest did not power off within $timeout_s s"
  exit 124
fi
if [ "$status" -ne 0 ]; then
  if [ ! -s "$dir/guest-console.log" ]; then
    echo "run.sh: qemu could not start (exit $status): $(head -c 2000 "$dir/qemu-stderr.txt")"
    exit 125
  fi
  echo "run.sh: qemu exited $status: $(head -c 2000 "$dir/qemu-stderr.txt")"
fi
if [ ! -f "$dir/guest-exit-status" ]; then
  echo "run.sh: the guest powered off without the command's exit status"
  exit 126
fi
exit "$(cat "$dir/guest-exit-status")"
