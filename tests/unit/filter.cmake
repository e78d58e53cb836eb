imucal_add_test(test_filter_units
  ${CMAKE_CURRENT_LIST_DIR}/test_kalman.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_gyro_preintegration.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_axis_angle_reference.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_calibration_json.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_reference_error_model.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_accel_pose_fit.cpp)
