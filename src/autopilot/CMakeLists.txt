# autopilot: a calibration as PX4's and ArduPilot's own parameters, and their parameter files
target_sources(imucal_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/board_rotation.cpp
  ${CMAKE_CURRENT_LIST_DIR}/calibration_parameters.cpp
  ${CMAKE_CURRENT_LIST_DIR}/parameter_file.cpp)
