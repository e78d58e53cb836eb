imucal_add_test(test_resampler ${CMAKE_CURRENT_LIST_DIR}/test_resampler.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_timeline_guard.cpp)
imucal_add_test(test_input_monitor ${CMAKE_CURRENT_LIST_DIR}/test_input_monitor.cpp)
