# reliability: faults, load and bad input, bounded in time
foreach(name test_unplug_cycles test_state_power_loss)
  imucal_add_test(${name} ${CMAKE_CURRENT_LIST_DIR}/${name}.cpp)
  target_link_libraries(${name} PRIVATE imucal::daemon)
endforeach()
target_link_libraries(test_unplug_cycles PRIVATE util)

# The real imucald driven by independent Python clients (standard library only); each script
# takes the build directory and finds imucald and imucal in it, so it runs on sanitizer builds too.
find_program(IMUCAL_PYTHON3 NAMES python3 REQUIRED)
foreach(name bad_requests bad_configs load_clients save_failures stopped_daemon shared_state_dir changed_capture)
  add_test(NAME reliability.${name}
           COMMAND ${IMUCAL_PYTHON3} ${CMAKE_CURRENT_LIST_DIR}/${name}.py ${PROJECT_BINARY_DIR})
  set_tests_properties(reliability.${name} PROPERTIES LABELS reliability TIMEOUT 300)
endforeach()
# It measures the worker's deadlines and the daemon's memory: nothing else may run beside it.
set_tests_properties(reliability.load_clients PROPERTIES RUN_SERIAL TRUE)
include(${CMAKE_CURRENT_LIST_DIR}/garbage.cmake)
