#!/usr/bin/env bash
# Fetches Debian's own kernel (the package linux-image-amd64 depends on) and builds a small
# initramfs for it: static busybox, tools/realkernel/init and the modules that the real-kernel
# tests need (virtio and 9p to mount the host's root, vcan and CAN_RAW, HID and uhid).
#   tools/realkernel/prepare.sh CACHE_DIR
# Prints two lines, the kernel image and the initramfs: CACHE_DIR/KEY/vmlinuz and
# CACHE_DIR/KEY/initramfs-HASH.cpio.gz. KEY is the kernel's version and its package's version, so
# the package is downloaded once per kernel version; HASH covers the init script and the module
# list, so a changed init rebuilds only the initramfs (a few seconds). Other versions are removed.
# Needs apt-get (download only: nothing is installed), dpkg-deb, modprobe and depmod (kmod),
# busybox-static and cpio. Exit code: 0, or 1 with the reason on stderr.
set -euo pipefail

[ $# -eq 1 ] || { echo "usage: tools/realkernel/prepare.sh CACHE_DIR" >&2; exit 2; }
here="$(cd "$(dirname "$0")" && pwd)"
cache="$1"
mkdir -p "$cache"
cache="$(cd "$cache" && pwd)"

# The modules to load, by name; their dependencies come first in modprobe's own order.
modules=(virtio virtio_ring virtio_pci_modern_dev virtio_pci_legacy_dev virtio_pci netfs fscache
  9pnet 9pnet_virtio 9p can-dev vcan can can-raw hid hid-generic uhid)
# Parameters given to insmod, by module file. hid-generic binds every HID device, also those
# that the kernel leaves to a device-specific driver (the DualShock 4's is hid-sony), which
# this initramfs does not load: the hidraw node is the same with either driver.
declare -A parameters=([hid.ko]="ignore_special_drivers=1")

for tool in apt-cache apt-get dpkg-deb modprobe depmod cpio gzip sha256sum; do
  command -v "$tool" >/dev/null || { echo "prepare.sh: $tool is missing" >&2; exit 1; }
done
busybox=/bin/busybox
[ -x "$busybox" ] || { echo "prepare.sh: $busybox is missing (package busybox-static)" >&2; exit 1; }
# A dynamically linked busybox would need the host's libraries inside the initramfs.
if LC_ALL=C ldd "$busybox" >/dev/null 2>&1; then
  echo "prepare.sh: $busybox is dynamically linked; install busybox-static" >&2
  exit 1
fi

# The kernel package that linux-image-amd64 currently depends on, and its version.
resolve() {
  package="$(apt-cache depends linux-image-amd64 2>/dev/null |
    sed -n 's/^ *Depends: \(linux-image-[0-9][^ ]*\)$/\1/p' | head -1)"
  [ -n "$package" ] || return 1
  package_version="$(apt-cache policy "$package" 2>/dev/null | sed -n 's/^ *Candidate: //p' | head -1)"
  [ -n "$package_version" ] && [ "$package_version" != "(none)" ] || return 1
  kernel_version="${package#linux-image-}"
  key="${kernel_version}_${package_version}"
  dir="$cache/$key"
}

# Downloads the package and keeps its kernel image and the modules (decompressed, in loading
# order in modules.list) in $dir; fetched=1 then. A download that fails leaves fetched=0; any
# other failure ends the script (never called where errexit is off).
download() {
  echo "prepare.sh: downloading $package $package_version" >&2
  work="$(mktemp -d "$cache/.download.XXXXXX")"
  trap 'rm -rf "$work"' EXIT
  # apt-get drops its privileges to _apt for the download: it must be able to write there.
  chmod 0777 "$work"
  if ! (cd "$work" && apt-get download -q "$package=$package_version" >&2); then
    rm -rf "$work"
    trap - EXIT
    return 0
  fi
  deb="$(find "$work" -maxdepth 1 -name '*.deb' | head -1)"
  [ -n "$deb" ] || { echo "prepare.sh: apt-get download left no package" >&2; exit 1; }
  dpkg-deb -x "$deb" "$work/root"
  rm -f "$deb"
  depmod -b "$work/root" "$kernel_version"
  staged="$work/$key"
  mkdir -p "$staged/modules"
  cp "$work/root/boot/vmlinuz-$kernel_version" "$staged/vmlinuz"
  : >"$staged/modules.list"
  # modprobe --show-depends lists each module after the ones it needs ("insmod PATH").
  for m in "${modules[@]}"; do
    modprobe -d "$work/root" -S "$kernel_version" --show-depends "$m" | sed -n 's/^insmod \([^ ]*\).*/\1/p'
  done | awk '!seen[$0]++' | while read -r path; do
    name="$(basename "$path")"
    case "$name" in
      *.ko) cp "$path" "$staged/modules/$name" ;;
      *.ko.xz) xz -dc "$path" >"$staged/modules/${name%.xz}"; name="${name%.xz}" ;;
      *.ko.zst) zstd -qdc "$path" >"$staged/modules/${name%.zst}"; name="${name%.zst}" ;;
      *) echo "prepare.sh: unexpected module file $path" >&2; exit 1 ;;
    esac
    echo "$name" >>"$staged/modules.list"
  done
  [ "$(wc -l <"$staged/modules.list")" -ge "${#modules[@]}" ] ||
    { echo "prepare.sh: modules missing from $package: $(tr '\n' ' ' <"$staged/modules.list")" >&2; exit 1; }
  rm -rf "$work/root" "$dir"
  mv "$staged" "$dir"
  rm -rf "$work"
  trap - EXIT
  fetched=1
}

# fetched=1 when $dir holds the current kernel, cached before or downloaded now.
fetch() {
  fetched=0
  if resolve; then
    if [ -f "$dir/vmlinuz" ] && [ -f "$dir/modules.list" ]; then
      fetched=1
    else
      download
    fi
  fi
}

fetch
# A package list too old to know the current kernel, or one whose kernel the archive no longer
# serves (a security update replaced it), is brought up to date once.
if [ "$fetched" -eq 0 ]; then
  as_root=()
  [ "$(id -u)" -eq 0 ] || as_root=(sudo)
  echo "prepare.sh: no kernel package to be had; running apt-get update" >&2
  "${as_root[@]}" apt-get update -qq >&2 || true
  fetch
  if [ "$fetched" -eq 0 ]; then
    # Still none (no network, say): a kernel cached earlier serves.
    newest="$(find "$cache" -mindepth 2 -maxdepth 2 -name modules.list -printf '%h\n' 2>/dev/null |
      sort -V | tail -1)"
    if [ -z "$newest" ]; then
      echo "prepare.sh: no kernel package could be downloaded and none is cached" >&2
      exit 1
    fi
    dir="$newest"
    key="$(basename "$dir")"
    echo "prepare.sh: using the cached kernel $key" >&2
  fi
fi
# Only the current version is kept.
find "$cache" -mindepth 1 -maxdepth 1 -type d ! -name "$key" ! -name '.download.*' -exec rm -rf {} +

hash="$( (cat "$here/init" "$dir/modules.list" "$busybox"; declare -p parameters) | sha256sum | cut -c1-16)"
initramfs="$dir/initramfs-$hash.cpio.gz"
if [ ! -f "$initramfs" ]; then
  tree="$(mktemp -d "$dir/.initramfs.XXXXXX")"
  trap 'rm -rf "$tree"' EXIT
  mkdir -p "$tree/bin" "$tree/lib/modules" "$tree/proc" "$tree/sys" "$tree/dev" "$tree/mnt"
  cp "$busybox" "$tree/bin/busybox"
  cp "$here/init" "$tree/init"
  chmod 0755 "$tree/init"
  cp "$dir/modules/"*.ko "$tree/lib/modules/"
  while read -r name; do
    echo "$name ${parameters[$name]:-}"
  done <"$dir/modules.list" >"$tree/modules.list"
  (cd "$tree" && find . | LC_ALL=C sort | cpio --quiet -o -H newc -R 0:0) | gzip -9 >"$initramfs.tmp"
  rm -f "$dir"/initramfs-*.cpio.gz
  mv "$initramfs.tmp" "$initramfs"
  rm -rf "$tree"
  trap - EXIT
fi
echo "$dir/vmlinuz"
echo "$initramfs"
