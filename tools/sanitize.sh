#!/usr/bin/env bash
# Runs the integration, daemon, API, service and reliability tests (ctest labels; the set is
# IMUCAL_SANITIZED_LABELS in tests/CMakeLists.txt) under sanitizers, each kind in a build
# directory of its own that builds only those tests and the programs they start:
#   asan  clang, AddressSanitizer + UndefinedBehaviorSanitizer (leaks included); the same
#         configure as tools/fuzz.sh, so the fuzz targets share its build directory
#   tsan  clang, ThreadSanitizer: the rings, the worker, the server and the readers under
#         their real threads
#   tools/sanitize.sh            both
#   tools/sanitize.sh asan|tsan  one
#   --fuzz-targets               also build tools/fuzz.sh's targets (ASan directory) while the
#                                last kind's tests run
# Environment: IMUCAL_ASAN_BUILD_DIR (default build-asan), IMUCAL_TSAN_BUILD_DIR (build-tsan).
# Each kind's tests run while the next kind builds.
# Exit code: non-zero when a build fails or a test fails or reports a sanitizer finding.
set -euo pipefail
cd "$(dirname "$0")/.."

kinds=()
fuzz_targets=0
for arg in "$@"; do
  case "$arg" in
    --fuzz-targets) fuzz_targets=1 ;;
    *) kinds+=("$arg") ;;
  esac
done
[ ${#kinds[@]} -gt 0 ] || kinds=(asan tsan)
labels="^($(sed -n 's/^set(IMUCAL_SANITIZED_LABELS \(.*\))$/\1/p' tests/CMakeLists.txt | tr ' ' '|'))\$"

. tools/sanitizer_build.sh
# Each kind's tests run while the next kind builds (they mostly wait on sockets, ptys and
# timers); their output is printed once they finish.
runs=()
for kind in "${kinds[@]}"; do
  case "$kind" in
    asan)
      # Findings end the test with a report; leaks count as findings.
      export ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1
      export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
      ;;
    tsan)
      export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/tests/tsan.supp"
      ;;
    -h|--help) sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "tools/sanitize.sh: unknown kind $kind (asan, tsan)" >&2; exit 2 ;;
  esac
  sanitizer_build "$kind"
  echo "== $kind: $build_dir"
  cmake --build "$build_dir" -j2 --target sanitized_tests
  log="$build_dir/sanitized-tests.log"
  ctest --test-dir "$build_dir" -j2 -L "$labels" -LE package --output-on-failure --timeout 900 \
    >"$log" 2>&1 &
  runs+=("$!:$kind:$log")
done
failed=()
if [ "$fuzz_targets" = 1 ]; then
  sanitizer_build asan
  echo "== fuzz targets: $build_dir"
  cmake --build "$build_dir" -j2 --target fuzz_targets || failed+=("fuzz-build")
fi
for run in "${runs[@]}"; do
  IFS=: read -r pid kind log <<<"$run"
  status=0
  wait "$pid" || status=$?
  echo "== $kind tests ($log)"
  cat "$log"
  [ "$status" -eq 0 ] || failed+=("$kind")
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "tools/sanitize.sh: failed: ${failed[*]}" >&2
  exit 1
fi
