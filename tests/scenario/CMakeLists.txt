include(${CMAKE_CURRENT_LIST_DIR}/scenario.cmake)
