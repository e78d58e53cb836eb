# daemon tests: configuration, state files, worker, transports, and imucald end to end
function(imucal_add_daemon_test name)
  imucal_add_test(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE imucal::daemon)
endfunction()

imucal_add_daemon_test(test_daemon_config ${CMAKE_CURRENT_LIST_DIR}/test_daemon_config.cpp)
imucal_add_daemon_test(test_state_file ${CMAKE_CURRENT_LIST_DIR}/test_state_file.cpp)
imucal_add_daemon_test(test_worker ${CMAKE_CURRENT_LIST_DIR}/test_worker.cpp)
imucal_add_daemon_test(test_wake_grid ${CMAKE_CURRENT_LIST_DIR}/test_wake_grid.cpp)
imucal_add_daemon_test(test_sample_rate_meter ${CMAKE_CURRENT_LIST_DIR}/test_sample_rate_meter.cpp)
imucal_add_daemon_test(test_mavlink_parameter_client ${CMAKE_CURRENT_LIST_DIR}/test_mavlink_parameter_client.cpp)
imucal_add_daemon_test(test_readers ${CMAKE_CURRENT_LIST_DIR}/test_readers.cpp)
target_link_libraries(test_readers PRIVATE util)

imucal_add_daemon_test(test_state_writer ${CMAKE_CURRENT_LIST_DIR}/test_state_writer.cpp)
imucal_add_daemon_test(test_late_save ${CMAKE_CURRENT_LIST_DIR}/test_late_save.cpp)

# imucald end to end through the shipped Python client (python/imucal_client.py)
find_program(IMUCAL_PYTHON3 NAMES python3 REQUIRED)
add_test(NAME daemon_e2e COMMAND ${IMUCAL_PYTHON3} ${CMAKE_CURRENT_LIST_DIR}/daemon_e2e.py ${PROJECT_BINARY_DIR})
set_tests_properties(daemon_e2e PROPERTIES TIMEOUT 300 LABELS daemon)

# imucald asks each device for its stream: a MAVLink autopilot written with node-mavlink
# (mavlink_autopilot.js) and a WitMotion sensor (witmotion_sensor.py); skipped (77) where node or
# node-mavlink is missing
add_test(NAME device_configuration COMMAND ${IMUCAL_PYTHON3} ${CMAKE_CURRENT_LIST_DIR}/device_configuration.py ${PROJECT_BINARY_DIR})
set_tests_properties(device_configuration PROPERTIES TIMEOUT 300 LABELS daemon SKIP_RETURN_CODE 77)
