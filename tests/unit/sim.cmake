# The IMU simulator, plus the `imucal sim` command (compiled in from
# tools/imucal so that the command is tested without spawning the program).
imucal_add_test(test_simulator
  ${CMAKE_CURRENT_LIST_DIR}/test_simulator.cpp
  ${PROJECT_SOURCE_DIR}/tools/imucal/sim_command.cpp
  ${PROJECT_SOURCE_DIR}/tools/imucal/wire_capture_writer.cpp)
