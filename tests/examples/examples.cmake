# The example streams (tests/examples/): one NAME_example.cpp per protocol of the table, which
# registers its stream under the row's name. They are compiled into each program that uses
# them (tests, the decoder benchmarks, the fuzz seed writer), which brings the protocol code.
file(GLOB IMUCAL_EXAMPLE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/*.cpp)
set(IMUCAL_EXAMPLE_DIR ${CMAKE_CURRENT_LIST_DIR})

function(imucal_use_example_streams target)
  target_sources(${target} PRIVATE ${IMUCAL_EXAMPLE_SOURCES})
  target_include_directories(${target} PRIVATE ${IMUCAL_EXAMPLE_DIR})
endfunction()
