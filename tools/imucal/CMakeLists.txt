# imucal: the offline multi-tool. Each subcommand lives in its own file.
add_executable(imucal main.cpp)
include(${CMAKE_CURRENT_LIST_DIR}/commands.cmake)
target_link_libraries(imucal PRIVATE imucal::core)
imucal_apply_build_settings(imucal)
install(TARGETS imucal RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
