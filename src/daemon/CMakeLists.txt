# daemon sources of imucal::daemon: configuration, devices, worker, state
target_sources(imucal_daemon PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/program_version.cpp
  ${CMAKE_CURRENT_LIST_DIR}/daemon_config.cpp
  ${CMAKE_CURRENT_LIST_DIR}/state_file.cpp
  ${CMAKE_CURRENT_LIST_DIR}/state_dir_lock.cpp
  ${CMAKE_CURRENT_LIST_DIR}/state_writer.cpp)
target_sources(imucal_daemon PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/device_channel.cpp
  ${CMAKE_CURRENT_LIST_DIR}/worker.cpp
  ${CMAKE_CURRENT_LIST_DIR}/device_manager.cpp)
target_sources(imucal_daemon PRIVATE ${CMAKE_CURRENT_LIST_DIR}/daemon_api.cpp)
