# imucal sim: the simulator subcommand.
target_sources(imucal PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/sim_command.cpp
  ${CMAKE_CURRENT_LIST_DIR}/wire_capture_writer.cpp)
