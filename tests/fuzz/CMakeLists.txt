# libFuzzer targets, one per decoder, plus the layout-file parser, the capture reader and
# replay transport, the daemon's configuration loader and the socket API's request path
# (IMUCAL_BUILD_FUZZ=ON, clang).
# Each is built with -fsanitize=fuzzer,address,undefined over an instrumented copy of the
# protocol sources, seeded by make_fuzz_seeds (each protocol's example streams, tests/examples/,
# and the worked vectors), and registered as a ctest test "fuzz.<name>" that runs for
# IMUCAL_FUZZ_SECONDS (label "fuzz"). A longer run: build/tests/fuzz/fuzz_mavlink CORPUS_DIR
# -max_total_time=600.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "IMUCAL_BUILD_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
endif()
set(IMUCAL_FUZZ_SECONDS 10 CACHE STRING "Seconds each fuzz target runs under ctest")

set(_fuzz_sanitize -fsanitize=address,undefined -fno-sanitize-recover=undefined
  -fno-omit-frame-pointer)

# The decoders under test, instrumented for coverage (the core library is not).
get_target_property(_core_sources imucal_core SOURCES)
list(FILTER _core_sources INCLUDE REGEX "/src/core/|/src/protocol/|/src/io/|/src/capture/")
add_library(imucal_fuzz_protocol STATIC ${_core_sources})
target_include_directories(imucal_fuzz_protocol PUBLIC ${PROJECT_SOURCE_DIR}/include
  ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(imucal_fuzz_protocol PUBLIC nlohmann_json::nlohmann_json PkgConfig::LIBZSTD
  PkgConfig::LIBLZ4 PkgConfig::ZLIB BZip2::BZip2 SQLite::SQLite3)
target_compile_definitions(imucal_fuzz_protocol PRIVATE
  IMUCAL_PROTOCOLS_SOURCE_DIR="${PROJECT_SOURCE_DIR}/protocols"
  IMUCAL_PROTOCOLS_INSTALL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/imucal/protocols")
target_compile_options(imucal_fuzz_protocol PUBLIC ${_fuzz_sanitize} -fsanitize=fuzzer-no-link)
target_link_options(imucal_fuzz_protocol PUBLIC -fsanitize=address,undefined)

# The configuration loader and the API's request path (line framing, dispatcher, watch
# parameters), instrumented likewise; only these few daemon sources, to keep the build short.
add_library(imucal_fuzz_daemon STATIC
  ${PROJECT_SOURCE_DIR}/src/daemon/daemon_config.cpp
  ${PROJECT_SOURCE_DIR}/src/transport/device_config.cpp
  ${PROJECT_SOURCE_DIR}/src/filter/filter_config.cpp
  ${PROJECT_SOURCE_DIR}/src/filter/filter_options.cpp
  ${PROJECT_SOURCE_DIR}/src/api/line_reassembler.cpp
  ${PROJECT_SOURCE_DIR}/src/api/reply_line.cpp
  ${PROJECT_SOURCE_DIR}/src/api/reply_text.cpp
  ${PROJECT_SOURCE_DIR}/src/api/request_dispatcher.cpp
  ${PROJECT_SOURCE_DIR}/src/api/watch_subscription.cpp)
target_include_directories(imucal_fuzz_daemon PUBLIC ${PROJECT_SOURCE_DIR}/src/api)
target_link_libraries(imucal_fuzz_daemon PUBLIC imucal_fuzz_protocol Boost::headers Eigen3::Eigen)
target_compile_options(imucal_fuzz_daemon PUBLIC ${_fuzz_sanitize} -fsanitize=fuzzer-no-link)

add_executable(make_fuzz_seeds ${CMAKE_CURRENT_LIST_DIR}/make_fuzz_seeds.cpp)
target_link_libraries(make_fuzz_seeds PRIVATE imucal_fuzz_protocol)
imucal_use_example_streams(make_fuzz_seeds)
target_compile_definitions(make_fuzz_seeds PRIVATE IMUCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set(_seeds ${CMAKE_CURRENT_BINARY_DIR}/seeds)
add_custom_command(OUTPUT ${_seeds}/stamp
  COMMAND make_fuzz_seeds ${_seeds}
  COMMAND ${CMAKE_COMMAND} -E touch ${_seeds}/stamp
  DEPENDS make_fuzz_seeds
  COMMENT "Writing fuzz seed corpora")
add_custom_target(fuzz_seeds ALL DEPENDS ${_seeds}/stamp)

# One fuzz target: fuzz_NAME from SOURCE, registered as the ctest test fuzz.NAME over its
# seeds (seeds/NAME).
add_custom_target(fuzz_targets)
function(imucal_add_fuzz_target _name _source)
  add_executable(fuzz_${_name} ${_source})
  add_dependencies(fuzz_targets fuzz_${_name})
  if(_name STREQUAL "rpc_request" OR _name STREQUAL "config")
    target_link_libraries(fuzz_${_name} PRIVATE imucal_fuzz_daemon)
  else()
    target_link_libraries(fuzz_${_name} PRIVATE imucal_fuzz_protocol)
  endif()
  target_compile_options(fuzz_${_name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${_name} PRIVATE -fsanitize=fuzzer)
  imucal_apply_build_settings(fuzz_${_name})
  add_dependencies(fuzz_${_name} fuzz_seeds)
  # The working corpus starts from the seeds; findings go to artifacts/.
  set(_corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus/${_name})
  set(_artifacts ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
  add_test(NAME fuzz.${_name}
    COMMAND sh -c "mkdir -p '${_corpus}' '${_artifacts}' && exec env ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \"$0\" -max_total_time=${IMUCAL_FUZZ_SECONDS} -seed=1 -rss_limit_mb=1024 -artifact_prefix='${_artifacts}/' '${_corpus}' '${_seeds}/${_name}'"
      $<TARGET_FILE:fuzz_${_name}>)
  set_tests_properties(fuzz.${_name} PROPERTIES LABELS fuzz TIMEOUT 600)
endfunction()

# Every stream protocol of the table that needs no layout gets fuzz_protocol.cpp as its target:
# the names and framing are read off the rows of kProtocols, so a new row is fuzzed without an
# edit here ({"NAME", "summary", Framing::kStream, false, ...).
file(READ ${PROJECT_SOURCE_DIR}/src/protocol/protocol_table.cpp _table)
# (semicolons and brackets in the summaries would split or join CMake list items)
string(REGEX REPLACE "[][;]" " " _table "${_table}")
string(REGEX MATCHALL "{\"[a-z0-9_]+\", \"[^\"]*\",[ \n]*Framing::kStream,[ \n]*false," _rows "${_table}")
set(_table_protocols "")
foreach(_row IN LISTS _rows)
  string(REGEX REPLACE "^{\"([a-z0-9_]+)\".*" "\\1" _protocol "${_row}")
  list(APPEND _table_protocols ${_protocol})
endforeach()
if(NOT "mavlink" IN_LIST _table_protocols)
  message(FATAL_ERROR "tests/fuzz: no stream protocol read off src/protocol/protocol_table.cpp")
endif()
foreach(_protocol IN LISTS _table_protocols)
  imucal_add_fuzz_target(${_protocol} ${CMAKE_CURRENT_LIST_DIR}/fuzz_protocol.cpp)
  target_compile_definitions(fuzz_${_protocol} PRIVATE IMUCAL_FUZZ_PROTOCOL="${_protocol}"
    IMUCAL_FUZZ_OPTIONS_FILE="${CMAKE_CURRENT_LIST_DIR}/protocol_options.json")
endforeach()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/protocol/protocol_table.cpp)

# The rest, one per fuzz_NAME.cpp here (the datagram and layout decoders, the layout parser,
# the capture reader, the configuration loader, the request path): a new one is a new file
# (tools/fuzz.sh runs whatever fuzz_targets builds).
file(GLOB _fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/fuzz_*.cpp)
list(REMOVE_ITEM _fuzz_sources ${CMAKE_CURRENT_LIST_DIR}/fuzz_protocol.cpp)
foreach(_source ${_fuzz_sources})
  get_filename_component(_name ${_source} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" _name ${_name})
  imucal_add_fuzz_target(${_name} ${_source})
endforeach()
