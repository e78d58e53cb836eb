#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz: one per stream protocol of the table, the datagram
# and layout decoders, the layout parser, the capture reader and replay transport, the daemon's
# config loader, the API's request path) with clang,
# ASan and UBSan, in the ASan build directory of tools/sanitize.sh (tools/sanitizer_build.sh),
# and runs each for a bounded time from its seed corpus (findings: BUILD/tests/fuzz/artifacts/).
#   tools/fuzz.sh            60 s per target
#   tools/fuzz.sh --quick    10 s per target (CI)
#   tools/fuzz.sh --seconds N [TARGET...]
# Targets run IMUCAL_FUZZ_JOBS at a time (default 2, one per core).
# Environment: IMUCAL_ASAN_BUILD_DIR (default build-asan). Exit code 1 if a target found a crash.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=60
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) seconds=10 ;;
    --seconds) seconds="$2"; shift ;;
    -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "tools/fuzz.sh: unknown option $1" >&2; exit 2 ;;
    *) targets+=("$1") ;;
  esac
  shift
done
. tools/sanitizer_build.sh
sanitizer_build asan -DIMUCAL_FUZZ_SECONDS="$seconds"
fuzz_dir="$build_dir/tests/fuzz"
# Every target tests/fuzz/CMakeLists.txt defines (one per stream protocol of the table, one per
# tests/fuzz/fuzz_NAME.cpp), as the build knows them, unless named on the command line.
if [ ${#targets[@]} -eq 0 ]; then
  cmake --build "$build_dir" -j2 --target fuzz_targets
  while read -r target; do targets+=("$target"); done < <(
    ninja -C "$build_dir" -t targets all | sed -n 's|^tests/fuzz/fuzz_\([a-z0-9_]*\): CXX_EXECUTABLE_LINKER.*|\1|p' | sort)
else
  cmake --build "$build_dir" -j2 --target "${targets[@]/#/fuzz_}"
fi
mkdir -p "$fuzz_dir/artifacts"
jobs="${IMUCAL_FUZZ_JOBS:-2}"

# One target for $seconds; its log in $fuzz_dir/fuzz_T.log, its verdict in fuzz_T.status.
fuzz_one() {
  local t="$1" corpus="$fuzz_dir/corpus/$1" log="$fuzz_dir/fuzz_$1.log" status=0
  mkdir -p "$corpus"
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    "$fuzz_dir/fuzz_$t" -max_total_time="$seconds" -seed=1 -rss_limit_mb=1024 -timeout=10 \
    -print_final_stats=1 -artifact_prefix="$fuzz_dir/artifacts/" "$corpus" "$fuzz_dir/seeds/$t" \
    >"$log" 2>&1 || status=$?
  echo "$status" >"$fuzz_dir/fuzz_$t.status"
}

# $jobs targets at a time (one per core by default).
echo "fuzzing ${#targets[@]} targets, ${seconds} s each, ${jobs} at a time"
running=0
for t in "${targets[@]}"; do
  if [ "$running" -ge "$jobs" ]; then
    wait -n || true
    running=$((running - 1))
  fi
  fuzz_one "$t" &
  running=$((running + 1))
done
wait || true

failed=()
for t in "${targets[@]}"; do
  log="$fuzz_dir/fuzz_$t.log"
  if [ "$(cat "$fuzz_dir/fuzz_$t.status" 2>/dev/null)" = 0 ]; then
    # One line per target: executions, coverage, corpus.
    execs=$(grep -m1 '^stat::number_of_executed_units' "$log" | awk '{print $2}')
    cov=$(grep -E '#[0-9]+.*(DONE|pulse|NEW|REDUCE)' "$log" | tail -1 | grep -o 'cov: [0-9]*' || true)
    ft=$(grep -E '#[0-9]+.*(DONE|pulse|NEW|REDUCE)' "$log" | tail -1 | grep -o 'ft: [0-9]*' || true)
    echo "fuzz_$t ok: ${execs:-?} executions, ${cov:-cov: ?}, ${ft:-ft: ?}, corpus $(ls "$fuzz_dir/corpus/$t" | wc -l) files"
  else
    echo "fuzz_$t FAILED (log: $log)"
    tail -40 "$log"
    failed+=("$t")
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "tools/fuzz.sh: findings in: ${failed[*]} (inputs in $fuzz_dir/artifacts/)" >&2
  exit 1
fi
