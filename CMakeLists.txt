cmake_minimum_required(VERSION 3.25)
project(imucald VERSION 0.1.0 LANGUAGES CXX)

option(IMUCAL_WERROR "Treat compiler warnings as errors" OFF)
option(IMUCAL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(IMUCAL_TSAN "Build with ThreadSanitizer" OFF)
option(IMUCAL_BUILD_TESTS "Build the test suite" ON)
option(IMUCAL_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(IMUCAL_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

find_program(IMUCAL_CCACHE ccache)
if(IMUCAL_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${IMUCAL_CCACHE})
endif()

include(GNUInstallDirs)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBSERIALPORT REQUIRED IMPORTED_TARGET libserialport)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
# chunk compression and checksums of ROS bags (MCAP; ROS 1 bags' bz2)
find_package(BZip2 REQUIRED)
pkg_check_modules(LIBZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LIBLZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(ZLIB REQUIRED IMPORTED_TARGET zlib)
# ROS 2 bags in sqlite3 storage (.db3)
find_package(SQLite3 REQUIRED)
# fast_float (header only): the decimal-to-double conversion of the sample CSV reader.
find_path(FAST_FLOAT_INCLUDE_DIR fast_float/fast_float.h REQUIRED)

# One place that applies the project's warnings and sanitizer flags to a target.
function(imucal_apply_build_settings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
    -Wno-sign-conversion)
  if(IMUCAL_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  # In a unity batch, GCC warns when a header's type uses one source's anonymous namespace.
  if(CMAKE_UNITY_BUILD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wno-subobject-linkage)
  endif()
  if(IMUCAL_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
      -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
  if(IMUCAL_TSAN)
    target_compile_options(${target} PRIVATE -fsanitize=thread -fno-omit-frame-pointer
      $<$<CXX_COMPILER_ID:GNU>:-Wno-tsan>)
    target_link_options(${target} PRIVATE -fsanitize=thread)
  endif()
endfunction()

include(${PROJECT_SOURCE_DIR}/tests/examples/examples.cmake)

add_subdirectory(src)
add_subdirectory(tools)
add_subdirectory(web)
if(IMUCAL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# Service-manager units, udev rules, install layout and the Debian package (last: it
# includes CPack after every install rule is declared).
add_subdirectory(systemd)
