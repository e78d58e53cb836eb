include(${CMAKE_CURRENT_LIST_DIR}/protocol.cmake)
