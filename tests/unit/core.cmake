imucal_add_test(test_run_main ${CMAKE_CURRENT_LIST_DIR}/test_run_main.cpp)
