# service tests: the libsystemd integration against a stand-in service manager, the installed
# units (systemd-analyze verify / security), and the Debian package.
include(${PROJECT_SOURCE_DIR}/systemd/ServiceLayout.cmake)

imucal_add_test(test_service_notifier ${CMAKE_CURRENT_LIST_DIR}/test_service_notifier.cpp)
target_link_libraries(test_service_notifier PRIVATE imucal::daemon)

add_executable(listen_fds_probe ${CMAKE_CURRENT_LIST_DIR}/listen_fds_probe.cpp)
target_link_libraries(listen_fds_probe PRIVATE imucal::daemon)
imucal_apply_build_settings(listen_fds_probe)
find_program(IMUCAL_SOCKET_ACTIVATE systemd-socket-activate)
if(NOT IMUCAL_SOCKET_ACTIVATE)
  set(IMUCAL_SOCKET_ACTIVATE "")
endif()
imucal_add_test(test_listen_fds ${CMAKE_CURRENT_LIST_DIR}/test_listen_fds.cpp)
target_link_libraries(test_listen_fds PRIVATE imucal::daemon)
target_compile_definitions(test_listen_fds PRIVATE
  IMUCAL_LISTEN_FDS_PROBE="$<TARGET_FILE:listen_fds_probe>"
  IMUCAL_SOCKET_ACTIVATE="${IMUCAL_SOCKET_ACTIVATE}")
add_dependencies(test_listen_fds listen_fds_probe)

# The install tree and the package hold the programs: run these after a full build.
# Exit code 77 means the tool the check needs (systemd-analyze, dpkg-deb) is not installed.
add_test(NAME service.installed_units
  COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/check_installed_units.sh ${CMAKE_COMMAND}
    ${PROJECT_BINARY_DIR} ${IMUCAL_SYSTEMD_UNITDIR} ${IMUCAL_SYSUSERSDIR} ${IMUCAL_UDEVRULESDIR})
add_test(NAME service.deb_package
  COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/check_deb_package.sh ${CMAKE_CPACK_COMMAND}
    ${PROJECT_BINARY_DIR} ${IMUCAL_SYSTEMD_UNITDIR} ${IMUCAL_SYSUSERSDIR} ${IMUCAL_UDEVRULESDIR}
    ${PROJECT_SOURCE_DIR})
set_tests_properties(service.installed_units service.deb_package PROPERTIES
  SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS package)

# The example configuration is one the daemon accepts.
if(TARGET imucald)
  add_test(NAME service.example_config
    COMMAND $<TARGET_FILE:imucald> --check-config ${PROJECT_SOURCE_DIR}/systemd/imucald.json)
  set_tests_properties(service.example_config PROPERTIES LABELS service)
endif()

# The daemon itself under a stand-in service manager (socket activation, notify, watchdog).
if(TARGET imucald)
  imucal_add_test(test_daemon_service ${CMAKE_CURRENT_LIST_DIR}/test_daemon_service.cpp)
  target_link_libraries(test_daemon_service PRIVATE imucal::client)
  target_compile_definitions(test_daemon_service PRIVATE
    IMUCAL_DAEMON="$<TARGET_FILE:imucald>"
    IMUCAL_SOCKET_ACTIVATE="${IMUCAL_SOCKET_ACTIVATE}")
  add_dependencies(test_daemon_service imucald)
endif()
