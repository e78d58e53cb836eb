imucal_add_test(test_sample_csv ${CMAKE_CURRENT_LIST_DIR}/test_sample_csv.cpp)
imucal_add_test(test_json_text ${CMAKE_CURRENT_LIST_DIR}/test_json_text.cpp)
imucal_add_test(test_capture ${CMAKE_CURRENT_LIST_DIR}/test_capture.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_capture_player.cpp)
imucal_add_test(test_foreign_file ${CMAKE_CURRENT_LIST_DIR}/test_foreign_file.cpp)
imucal_add_test(test_read_ahead_file ${CMAKE_CURRENT_LIST_DIR}/test_read_ahead_file.cpp)
imucal_add_test(test_special_outputs ${CMAKE_CURRENT_LIST_DIR}/test_special_outputs.cpp)
