imucal_add_test(test_calibration_scenarios
  ${CMAKE_CURRENT_LIST_DIR}/scenario_runner.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_paper_method.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_robust_method.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_reference_errors.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_thermal_offset.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_guidance.cpp)
# real recordings from ../shared/data (never copied here); skipped when absent
imucal_add_test(test_broad_recordings ${CMAKE_CURRENT_LIST_DIR}/test_broad_recordings.cpp)
imucal_add_test(test_imu_tk_recording ${CMAKE_CURRENT_LIST_DIR}/test_imu_tk_recording.cpp)
