# Google Benchmark programs: throughput of the hot paths, kept out of the test suite because
# tests must not depend on wall-clock speed.
find_package(benchmark REQUIRED)

# One helper to declare a benchmark program from its sources.
function(imucal_add_bench name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE imucal::core benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE IMUCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  imucal_apply_build_settings(${name})
endfunction()

imucal_add_bench(bench_sample_csv ${CMAKE_CURRENT_LIST_DIR}/bench_sample_csv.cpp)
imucal_add_bench(bench_decoders ${CMAKE_CURRENT_LIST_DIR}/bench_decoders.cpp)
imucal_use_example_streams(bench_decoders)
imucal_add_bench(bench_filter ${CMAKE_CURRENT_LIST_DIR}/bench_filter.cpp)
imucal_add_bench(bench_pipeline ${CMAKE_CURRENT_LIST_DIR}/bench_pipeline.cpp)
# bench_pipeline also times the server's request dispatcher, an internal class of the daemon.
target_link_libraries(bench_pipeline PRIVATE imucal::daemon)
target_include_directories(bench_pipeline PRIVATE ${PROJECT_SOURCE_DIR}/src/api)

# The floor for the live figures: a thread that only wakes at the worker's rate.
add_executable(wakeup_floor ${CMAKE_CURRENT_LIST_DIR}/wakeup_floor.cpp)
imucal_apply_build_settings(wakeup_floor)

# The floor for the socket figures: a Unix-socket server that answers every line at once.
add_executable(echo_floor ${CMAKE_CURRENT_LIST_DIR}/echo_floor.cpp)
imucal_apply_build_settings(echo_floor)

# The socket figures' client: request/reply round trips timed with nothing else in the way.
add_executable(rpc_round_trip ${CMAKE_CURRENT_LIST_DIR}/rpc_round_trip.cpp)
imucal_apply_build_settings(rpc_round_trip)
