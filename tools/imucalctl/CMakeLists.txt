# imucalctl: the socket client (docs/contracts.md §1). Shares the option parser of the imucal tool (core/cli_args.hpp).
add_executable(imucalctl
  ${CMAKE_CURRENT_LIST_DIR}/main.cpp
  ${CMAKE_CURRENT_LIST_DIR}/guidance_view.cpp
  ${CMAKE_CURRENT_LIST_DIR}/parameter_commands.cpp
  ${CMAKE_CURRENT_LIST_DIR}/text_table.cpp
  ${CMAKE_CURRENT_LIST_DIR}/views.cpp
  ${CMAKE_CURRENT_LIST_DIR}/watch_command.cpp
  ${CMAKE_CURRENT_LIST_DIR}/web_command.cpp)
target_include_directories(imucalctl PRIVATE ${PROJECT_SOURCE_DIR}/tools/imucal)
target_link_libraries(imucalctl PRIVATE imucal::client imucal::core)
target_compile_definitions(imucalctl PRIVATE IMUCAL_VERSION="${PROJECT_VERSION}")
# imucalctl web serves the built view (web/): installed, else this build tree's
target_compile_definitions(imucalctl PRIVATE
  IMUCAL_WEB_ROOT="${CMAKE_INSTALL_FULL_DATADIR}/imucald/web"
  IMUCAL_WEB_BUILD_ROOT="${PROJECT_BINARY_DIR}/web")
imucal_apply_build_settings(imucalctl)
install(TARGETS imucalctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
