# End-to-end tests of the imucal program (found through IMUCAL_BINARY_DIR).
foreach(_test test_decode_cli test_replay_protocols test_wire_streams test_emulate_cli
              test_real_logs test_ros_bags)
  imucal_add_test(${_test} ${CMAKE_CURRENT_LIST_DIR}/${_test}.cpp)
  add_dependencies(${_test} imucal)
endforeach()
