target_sources(imucal PRIVATE ${CMAKE_CURRENT_LIST_DIR}/replay_command.cpp
  ${CMAKE_CURRENT_LIST_DIR}/decode_command.cpp
  ${CMAKE_CURRENT_LIST_DIR}/emulate_command.cpp
  ${CMAKE_CURRENT_LIST_DIR}/capture_command.cpp)
include(${CMAKE_CURRENT_LIST_DIR}/sim.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/plot.cmake)
