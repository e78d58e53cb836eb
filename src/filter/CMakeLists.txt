target_sources(imucal_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/accel_pose_fit.cpp
  ${CMAKE_CURRENT_LIST_DIR}/filter_config.cpp
  ${CMAKE_CURRENT_LIST_DIR}/filter_counters.cpp
  ${CMAKE_CURRENT_LIST_DIR}/guidance.cpp
  ${CMAKE_CURRENT_LIST_DIR}/paper_dual_kalman.cpp
  ${CMAKE_CURRENT_LIST_DIR}/reference_error_fits.cpp
  ${CMAKE_CURRENT_LIST_DIR}/soft_iron_ellipsoid_fit.cpp
  ${CMAKE_CURRENT_LIST_DIR}/thermal_offset_fit.cpp
  ${CMAKE_CURRENT_LIST_DIR}/robust_calibrator_gyro_references_as_perfect.cpp
  ${CMAKE_CURRENT_LIST_DIR}/robust_calibrator_with_accel_errors.cpp
  ${CMAKE_CURRENT_LIST_DIR}/robust_calibrator_with_reference_errors.cpp
  ${CMAKE_CURRENT_LIST_DIR}/make_calibrator.cpp)
# The calibrator's instantiations are the heaviest sources there are: each compiles on its own,
# beside the others, instead of in one batch.
set_source_files_properties(
  ${CMAKE_CURRENT_LIST_DIR}/robust_calibrator_gyro_references_as_perfect.cpp
  ${CMAKE_CURRENT_LIST_DIR}/robust_calibrator_with_accel_errors.cpp
  ${CMAKE_CURRENT_LIST_DIR}/robust_calibrator_with_reference_errors.cpp
  TARGET_DIRECTORY imucal_core PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
