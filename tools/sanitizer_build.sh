# Sourced by tools/sanitize.sh and tools/fuzz.sh: configures the clang build directory of one
# sanitizer kind, so that the sanitized tests and the fuzz targets share one configure (and one
# compile of every source) per kind.
#   sanitizer_build KIND  →  sets $build_dir; KIND is asan (ASan+UBSan, with the fuzz targets)
#                            or tsan
# Environment: IMUCAL_ASAN_BUILD_DIR (default build-asan), IMUCAL_TSAN_BUILD_DIR (build-tsan).
# -O1 -g1 and unity batches: the usual sanitizer optimisation with line-level stack traces, and
# each heavy header set (Asio, Eigen, JSON) parsed once per batch of sources instead of per file.
sanitizer_build() {
  local flags
  case "$1" in
    asan)
      build_dir="${IMUCAL_ASAN_BUILD_DIR:-build-asan}"
      flags=(-DIMUCAL_SANITIZE=ON -DIMUCAL_BUILD_FUZZ=ON) ;;
    tsan)
      build_dir="${IMUCAL_TSAN_BUILD_DIR:-build-tsan}"
      flags=(-DIMUCAL_TSAN=ON) ;;
    *) echo "sanitizer_build: unknown kind $1 (asan, tsan)" >&2; return 2 ;;
  esac
  CC=clang CXX=clang++ cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -DCMAKE_UNITY_BUILD=ON \
    -DCMAKE_UNITY_BUILD_BATCH_SIZE=8 -DIMUCAL_BUILD_BENCH=OFF -DIMUCAL_WERROR=ON "${flags[@]}" "${@:2}" \
    >/dev/null
}
