# imucal sim: the simulator subcommand and the option parser it shares with other subcommands.
target_sources(imucal PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/sim_command.cpp
  ${CMAKE_CURRENT_LIST_DIR}/wire_capture_writer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/cli_args.cpp)
