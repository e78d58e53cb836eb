# Protocol decoder/encoder tests (tests/protocol/). Each program runs in well under a second.
# test_mavlink also decodes a stream written by node-mavlink (tests/protocol/mavlink_vectors.js)
# when `node` and the npm package node-mavlink are installed, and skips that test otherwise.
imucal_add_test(test_proto_witmotion ${CMAKE_CURRENT_LIST_DIR}/test_witmotion.cpp)
imucal_add_test(test_proto_witmotion_commands ${CMAKE_CURRENT_LIST_DIR}/test_witmotion_commands.cpp)
imucal_add_test(test_proto_mavlink ${CMAKE_CURRENT_LIST_DIR}/test_mavlink.cpp)
imucal_add_test(test_proto_mavlink_link ${CMAKE_CURRENT_LIST_DIR}/test_mavlink_link.cpp)
imucal_add_test(test_proto_can ${CMAKE_CURRENT_LIST_DIR}/test_can.cpp)
imucal_add_test(test_proto_candump ${CMAKE_CURRENT_LIST_DIR}/test_candump.cpp)
imucal_add_test(test_proto_hid ${CMAKE_CURRENT_LIST_DIR}/test_hid.cpp)
imucal_add_test(test_proto_csv_lines ${CMAKE_CURRENT_LIST_DIR}/test_csv_lines.cpp)
imucal_add_test(test_proto_table ${CMAKE_CURRENT_LIST_DIR}/test_protocol_table.cpp)
# Every row of the table has an example stream (tests/examples/) that decodes as it says.
imucal_add_test(test_proto_example_streams ${CMAKE_CURRENT_LIST_DIR}/test_example_streams.cpp)
imucal_use_example_streams(test_proto_example_streams)
# test_ulog and test_dataflash compare real logs from ../shared/data/logs (skipped when absent)
# with the independent readers in tests/reference/ (run by /usr/bin/python3).
imucal_add_test(test_proto_ulog ${CMAKE_CURRENT_LIST_DIR}/test_ulog.cpp)
imucal_add_test(test_proto_dataflash ${CMAKE_CURRENT_LIST_DIR}/test_dataflash.cpp)
# (their hand-built logs come from the example streams' writers)
target_include_directories(test_proto_ulog PRIVATE ${IMUCAL_EXAMPLE_DIR})
target_include_directories(test_proto_dataflash PRIVATE ${IMUCAL_EXAMPLE_DIR})
# test_dataflash_text has the same log converted to the text form by the reference reader.
imucal_add_test(test_proto_dataflash_text ${CMAKE_CURRENT_LIST_DIR}/test_dataflash_text.cpp)
imucal_add_test(test_proto_witmotion_record ${CMAKE_CURRENT_LIST_DIR}/test_witmotion_record.cpp)
# The skeleton decoder to copy for a new protocol (protocols/skeleton/), kept building and tested.
imucal_add_test(test_proto_skeleton ${CMAKE_CURRENT_LIST_DIR}/test_skeleton_decoder.cpp
  ${PROJECT_SOURCE_DIR}/protocols/skeleton/skeleton_decoder.cpp
  ${PROJECT_SOURCE_DIR}/protocols/skeleton/skeleton_example.cpp)
imucal_use_example_streams(test_proto_skeleton)
target_include_directories(test_proto_skeleton PRIVATE ${PROJECT_SOURCE_DIR}/protocols/skeleton)
