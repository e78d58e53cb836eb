# api sources of imucal::daemon: the JSON-RPC server (docs/contracts.md §4)
target_sources(imucal_daemon PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/connection_manager.cpp
  ${CMAKE_CURRENT_LIST_DIR}/line_reassembler.cpp
  ${CMAKE_CURRENT_LIST_DIR}/output_queue.cpp
  ${CMAKE_CURRENT_LIST_DIR}/reply_line.cpp
  ${CMAKE_CURRENT_LIST_DIR}/reply_text.cpp
  ${CMAKE_CURRENT_LIST_DIR}/request_dispatcher.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rpc_connection.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rpc_server.cpp
  ${CMAKE_CURRENT_LIST_DIR}/tcp_address.cpp
  ${CMAKE_CURRENT_LIST_DIR}/unix_socket_file.cpp
  ${CMAKE_CURRENT_LIST_DIR}/watch_subscription.cpp)
