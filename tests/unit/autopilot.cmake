imucal_add_test(test_autopilot_parameters ${CMAKE_CURRENT_LIST_DIR}/test_autopilot_parameters.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_parameter_file.cpp)
