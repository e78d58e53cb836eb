# transport sources of imucal::daemon: one reader per kind of device
target_sources(imucal_daemon PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/device_config.cpp
  ${CMAKE_CURRENT_LIST_DIR}/reader.cpp
  ${CMAKE_CURRENT_LIST_DIR}/record_reader.cpp
  ${CMAKE_CURRENT_LIST_DIR}/make_configurer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/make_reader.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mavlink_configurer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mavlink_parameter_client.cpp
  ${CMAKE_CURRENT_LIST_DIR}/witmotion_configurer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/serial_port.cpp
  ${CMAKE_CURRENT_LIST_DIR}/serial_reader.cpp
  ${CMAKE_CURRENT_LIST_DIR}/hidraw_device.cpp
  ${CMAKE_CURRENT_LIST_DIR}/hidraw_reader.cpp
  ${CMAKE_CURRENT_LIST_DIR}/socketcan_reader.cpp
  ${CMAKE_CURRENT_LIST_DIR}/replay_reader.cpp)
