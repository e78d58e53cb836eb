# Unit tests, one fragment per concern so that each area lists its own test programs.
include(${CMAKE_CURRENT_LIST_DIR}/core.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/math.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/io.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/sim.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/filter.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/pipeline.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/autopilot.cmake)
