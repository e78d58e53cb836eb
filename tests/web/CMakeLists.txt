# The live view in a real browser: Debian's chromium driven by playwright-core (web/'s pinned
# dev dependency) against `imucalctl web` on a daemon replaying a capture. Exit code 77 (skip,
# with the reason printed) only where chromium, node or the npm packages are missing.
add_test(NAME web.live_view_in_chromium
  COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/run_browser_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}/web)
set_tests_properties(web.live_view_in_chromium PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS browser)
