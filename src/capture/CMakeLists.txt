# capture: recorded frames with their header, read, written and played at their own pace
target_sources(imucal_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/bag_directory.cpp
  ${CMAKE_CURRENT_LIST_DIR}/capture_format.cpp
  ${CMAKE_CURRENT_LIST_DIR}/capture_header.cpp
  ${CMAKE_CURRENT_LIST_DIR}/capture_player.cpp
  ${CMAKE_CURRENT_LIST_DIR}/capture_reader.cpp
  ${CMAKE_CURRENT_LIST_DIR}/capture_writer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/candump_log_writer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/sqlite_bag_source.cpp)
