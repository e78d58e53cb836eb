#!/usr/bin/env bash
# Installs what is missing (Debian 12), builds imucald, then runs the demo or the test suite.
#   tools/setup.sh demo   simulate the paper's experiment, calibrate it with both methods,
#                         print the estimates against the truth and write the plot
#   tools/setup.sh test   build with warnings as errors and run every test
set -euo pipefail
cd "$(dirname "$0")/.."

mode="${1:-demo}"
case "$mode" in demo|test) ;; *) echo "usage: tools/setup.sh demo|test" >&2; exit 2 ;; esac

packages=(cmake ninja-build g++ ccache pkg-config libeigen3-dev libboost-dev libspdlog-dev
  nlohmann-json3-dev libgtest-dev libgmock-dev libbenchmark-dev python3-matplotlib python3-numpy
  clang libclang-rt-14-dev libserialport-dev libsystemd-dev libfast-float-dev libzstd-dev liblz4-dev zlib1g-dev libbz2-dev
  libsqlite3-dev dpkg-dev file systemd fakeroot)
# node and npm build the live view (web/); the tests drive it in Debian's chromium
command -v node >/dev/null || packages+=(nodejs)
command -v npm >/dev/null || packages+=(npm)
# the tests also check imucal against other implementations: chromium drives the live view,
# can-utils reads and writes candump logs and plays them on vcan; qemu boots Debian's kernel
# with a busybox initramfs (cpio, kmod) for the real-kernel tests (tests/realkernel)
[ "$mode" = test ] && packages+=(chromium can-utils qemu-system-x86 busybox-static cpio kmod)
# ROS's own rosbag writes the ROS 1 bags the tests read (tests/protocol/rosbag_vectors.py)
[ "$mode" = test ] && packages+=(python3-rosbag python3-sensor-msgs)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  as_root=()
  [ "$(id -u)" -eq 0 ] || as_root=(sudo)
  echo "installing: ${missing[*]}"
  "${as_root[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${as_root[@]}" apt-get install -y -qq "${missing[@]}" >/dev/null
fi

# The live view's front-end packages, as web/package-lock.json pins them (npm ci checks the
# lock file's hashes). Without them the view is not built: the demo goes on, the tests may not.
if [ ! -f web/node_modules/.package-lock.json ] || [ web/package-lock.json -nt web/node_modules/.package-lock.json ]; then
  if ! (cd web && npm ci --no-audit --no-fund --loglevel=error); then
    [ "$mode" = test ] && { echo "npm ci in web/ failed" >&2; exit 1; }
    echo "warning: npm ci in web/ failed; the live view (imucalctl web) is not built" >&2
  fi
fi

# The tests' peers from npm (tests/package-lock.json): node-mavlink writes the MAVLink frames the
# decoder must read. Only the tests need them.
if [ "$mode" = test ] &&
  { [ ! -f tests/node_modules/.package-lock.json ] || [ tests/package-lock.json -nt tests/node_modules/.package-lock.json ]; }; then
  (cd tests && npm ci --no-audit --no-fund --loglevel=error) || { echo "npm ci in tests/ failed" >&2; exit 1; }
fi

build_dir="${IMUCAL_BUILD_DIR:-build}"
werror=OFF
[ "$mode" = test ] && werror=ON
# Unity batches of 8 sources: Asio, Eigen and JSON are parsed once per batch instead of once per
# file. -g1 (line tables: backtraces and profiles) instead of -g: a fifth less compile time.
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DIMUCAL_WERROR="$werror" \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" -DCMAKE_UNITY_BUILD=ON \
  -DCMAKE_UNITY_BUILD_BATCH_SIZE=8 >/dev/null
cmake --build "$build_dir" -j2

if [ "$mode" = demo ]; then
  exec tools/demo.sh "$build_dir"
fi
ctest --test-dir "$build_dir" -j2 --output-on-failure --timeout 600
