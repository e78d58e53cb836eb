# api tests: the JSON-RPC server over a Unix socket against a fake handler, and imucalctl.
imucal_add_test(test_line_framing ${CMAKE_CURRENT_LIST_DIR}/test_line_framing.cpp)
target_link_libraries(test_line_framing PRIVATE imucal::daemon)
target_include_directories(test_line_framing PRIVATE ${PROJECT_SOURCE_DIR}/src/api)

imucal_add_test(test_rpc_server ${CMAKE_CURRENT_LIST_DIR}/test_rpc_server.cpp)
target_link_libraries(test_rpc_server PRIVATE imucal::daemon)

imucal_add_test(test_late_replies ${CMAKE_CURRENT_LIST_DIR}/test_late_replies.cpp)
target_link_libraries(test_late_replies PRIVATE imucal::daemon)

imucal_add_test(test_imucalctl ${CMAKE_CURRENT_LIST_DIR}/test_imucalctl.cpp)
target_link_libraries(test_imucalctl PRIVATE imucal::daemon)
add_dependencies(test_imucalctl imucalctl)
imucal_add_test(test_imucalctl_web ${CMAKE_CURRENT_LIST_DIR}/test_imucalctl_web.cpp)
target_link_libraries(test_imucalctl_web PRIVATE imucal::daemon)
add_dependencies(test_imucalctl_web imucalctl)

# Not a test: p50/p99 latency of `calibration` with N watching clients (prints a table).
add_executable(rpc_latency ${CMAKE_CURRENT_LIST_DIR}/rpc_latency.cpp)
target_link_libraries(rpc_latency PRIVATE imucal::daemon)
target_include_directories(rpc_latency PRIVATE ${PROJECT_SOURCE_DIR}/tests)
imucal_apply_build_settings(rpc_latency)

imucal_add_test(test_client_library ${CMAKE_CURRENT_LIST_DIR}/test_client_library.cpp)
target_link_libraries(test_client_library PRIVATE imucal::daemon imucal::client)
