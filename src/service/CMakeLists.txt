# service sources of imucal::daemon: service-manager notifications, watchdog, socket activation
target_sources(imucal_daemon PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/service_notifier.cpp
  ${CMAKE_CURRENT_LIST_DIR}/watchdog_feeder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/listen_fds.cpp)
