# daemon tests: configuration, state files, worker, transports, and imucald end to end
function(imucal_add_daemon_test name)
  imucal_add_test(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE imucal::daemon)
endfunction()

imucal_add_daemon_test(test_daemon_config ${CMAKE_CURRENT_LIST_DIR}/test_daemon_config.cpp)
imucal_add_daemon_test(test_state_file ${CMAKE_CURRENT_LIST_DIR}/test_state_file.cpp)
imucal_add_daemon_test(test_worker ${CMAKE_CURRENT_LIST_DIR}/test_worker.cpp)
imucal_add_daemon_test(test_wake_grid ${CMAKE_CURRENT_LIST_DIR}/test_wake_grid.cpp)
imucal_add_daemon_test(test_readers ${CMAKE_CURRENT_LIST_DIR}/test_readers.cpp)
target_link_libraries(test_readers PRIVATE util)

imucal_add_daemon_test(test_state_writer ${CMAKE_CURRENT_LIST_DIR}/test_state_writer.cpp)

# imucald end to end through the shipped Python client (python/imucal_client.py)
find_program(IMUCAL_PYTHON3 NAMES python3 REQUIRED)
add_test(NAME daemon_e2e COMMAND ${IMUCAL_PYTHON3} ${CMAKE_CURRENT_LIST_DIR}/daemon_e2e.py ${PROJECT_BINARY_DIR})
set_tests_properties(daemon_e2e PROPERTIES TIMEOUT 300 LABELS daemon)

# imucald asks a MAVLink autopilot (tests/daemon/mavlink_autopilot.js, node-mavlink) for its IMU
# stream; skipped (77) where node or node-mavlink is missing
add_test(NAME stream_requests COMMAND ${IMUCAL_PYTHON3} ${CMAKE_CURRENT_LIST_DIR}/stream_requests.py ${PROJECT_BINARY_DIR})
set_tests_properties(stream_requests PROPERTIES TIMEOUT 300 LABELS daemon SKIP_RETURN_CODE 77)
