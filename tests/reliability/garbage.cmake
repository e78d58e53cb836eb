# Garbage: ~10 MB of random bytes or records with valid frames interleaved, per protocol of the
# table: one case file per protocol in garbage/ (garbage_NAME.cpp), run by test_garbage_streams.cpp
# for the rows of the table. IMUCAL_GARBAGE_MB scales it (e.g. for sanitizer builds).
file(GLOB _garbage_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/garbage/garbage_*.cpp)
imucal_add_test(test_garbage_streams ${CMAKE_CURRENT_LIST_DIR}/test_garbage_streams.cpp ${_garbage_sources})
imucal_use_example_streams(test_garbage_streams)
