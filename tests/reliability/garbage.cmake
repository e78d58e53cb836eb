# Garbage: ~10 MB of random bytes or records with valid frames interleaved, per protocol.
# IMUCAL_GARBAGE_MB scales it (e.g. for sanitizer builds).
imucal_add_test(test_garbage_streams ${CMAKE_CURRENT_LIST_DIR}/test_garbage_streams.cpp)
