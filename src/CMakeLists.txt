# imucal::calibration — the calibration object (docs/contracts.md §3) and the names of the
# filter's options: what a client needs to read the daemon's results, and nothing else.
add_library(imucal_calibration STATIC
  ${CMAKE_CURRENT_LIST_DIR}/filter/calibration.cpp
  ${CMAKE_CURRENT_LIST_DIR}/filter/filter_options.cpp)
add_library(imucal::calibration ALIAS imucal_calibration)
target_include_directories(imucal_calibration PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(imucal_calibration PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
imucal_apply_build_settings(imucal_calibration)

# imucal::client — the client library that ships (include/imucal/client.hpp): imucalctl's and
# the users' programs' way to the socket.
add_library(imucal_client STATIC ${CMAKE_CURRENT_LIST_DIR}/client/client.cpp)
add_library(imucal::client ALIAS imucal_client)
target_link_libraries(imucal_client PUBLIC imucal::calibration)
imucal_apply_build_settings(imucal_client)
add_subdirectory(client)

# imucal::core — the library every program and test links.
add_library(imucal_core STATIC)
add_library(imucal::core ALIAS imucal_core)
# The installed headers (include/) and the project's own, which live beside their sources
# (src/CONCERN/NAME.hpp, included as "CONCERN/NAME.hpp").
target_include_directories(imucal_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>)
target_link_libraries(imucal_core PUBLIC imucal::calibration Eigen3::Eigen Boost::headers
  spdlog::spdlog nlohmann_json::nlohmann_json Threads::Threads)
target_link_libraries(imucal_core PRIVATE PkgConfig::LIBZSTD PkgConfig::LIBLZ4 PkgConfig::ZLIB BZip2::BZip2
  SQLite::SQLite3)
target_include_directories(imucal_core SYSTEM PRIVATE ${FAST_FLOAT_INCLUDE_DIR})
target_compile_definitions(imucal_core PUBLIC IMUCAL_VERSION="${PROJECT_VERSION}")
imucal_apply_build_settings(imucal_core)

# Each concern lists its own sources.
add_subdirectory(core)
add_subdirectory(math)
add_subdirectory(io)
add_subdirectory(sim)
add_subdirectory(reference)
add_subdirectory(filter)
add_subdirectory(pipeline)
add_subdirectory(protocol)
add_subdirectory(autopilot)
add_subdirectory(capture)

# imucal::daemon — transports, the JSON-RPC API, the worker and service-manager integration.
# Separate from the core so that offline tools and the filter tests need none of the system
# libraries below.
add_library(imucal_daemon STATIC)
add_library(imucal::daemon ALIAS imucal_daemon)
target_link_libraries(imucal_daemon PUBLIC imucal::core PkgConfig::LIBSERIALPORT
  PkgConfig::LIBSYSTEMD)
imucal_apply_build_settings(imucal_daemon)
add_subdirectory(transport)
add_subdirectory(api)
add_subdirectory(daemon)
add_subdirectory(service)
add_subdirectory(imucald)
