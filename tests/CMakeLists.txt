find_package(GTest REQUIRED)
include(GoogleTest)

# The test programs that also run under ASan+UBSan and TSan (tools/sanitize.sh builds only
# this target in its sanitizer build directories, with the programs the tests start).
set(IMUCAL_SANITIZED_LABELS integration daemon api service reliability)
add_custom_target(sanitized_tests)

# One helper to declare a test program from its sources. Its tests carry the name of the
# directory that declares them as a ctest label (unit, protocol, scenario, integration, daemon,
# api, service, reliability), which is how tools/sanitize.sh picks what runs under sanitizers.
function(imucal_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE imucal::core GTest::gtest GTest::gtest_main GTest::gmock)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR})
  target_compile_definitions(${name} PRIVATE IMUCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    IMUCAL_BINARY_DIR="${PROJECT_BINARY_DIR}")
  imucal_apply_build_settings(${name})
  get_filename_component(_label ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${_label})
  if(_label IN_LIST IMUCAL_SANITIZED_LABELS)
    add_dependencies(sanitized_tests ${name})
  endif()
endfunction()

add_subdirectory(unit)
add_subdirectory(protocol)
add_subdirectory(scenario)
add_subdirectory(integration)
add_subdirectory(daemon)
add_subdirectory(api)
add_subdirectory(service)
add_subdirectory(reliability)
add_subdirectory(web)
add_subdirectory(layers)
add_subdirectory(realkernel)
add_dependencies(sanitized_tests imucald imucal imucalctl)
if(IMUCAL_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
