target_sources(imucal_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/atomic_file.cpp
  ${CMAKE_CURRENT_LIST_DIR}/csv_column_map.cpp
  ${CMAKE_CURRENT_LIST_DIR}/decimal_seconds.cpp
  ${CMAKE_CURRENT_LIST_DIR}/file_reading.cpp
  ${CMAKE_CURRENT_LIST_DIR}/foreign_file.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mapped_file.cpp
  ${CMAKE_CURRENT_LIST_DIR}/pacing_clock.cpp
  ${CMAKE_CURRENT_LIST_DIR}/pipe_spool.cpp
  ${CMAKE_CURRENT_LIST_DIR}/read_ahead_file.cpp
  ${CMAKE_CURRENT_LIST_DIR}/sample_csv_reader.cpp
  ${CMAKE_CURRENT_LIST_DIR}/sample_csv_writer.cpp)
