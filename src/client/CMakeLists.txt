# What another program may use, installed: the client library, the calibration object it
# returns and the headers those need (README, "Client libraries"), with a pkg-config file and a
# CMake package, and the Python module.
install(TARGETS imucal_client imucal_calibration EXPORT imucalTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
# include/ holds exactly what another program may use: client.hpp and the headers it includes.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/imucal DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT imucalTargets NAMESPACE imucal:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/imucal)
include(CMakePackageConfigHelpers)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/imucalConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/imucalConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/imucal)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/imucalConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/imucalConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/imucalConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/imucal)
# The prefix is found from the file's own place, so that the package (prefix /usr) and a
# `cmake --install --prefix` elsewhere both hold a file that points at its own tree.
file(RELATIVE_PATH IMUCAL_PC_PREFIX_FROM_PCFILEDIR
  /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
configure_file(${PROJECT_SOURCE_DIR}/cmake/imucal-client.pc.in
  ${CMAKE_CURRENT_BINARY_DIR}/imucal-client.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/imucal-client.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
# The Python module: stdlib only, where Debian's python3 finds it.
install(FILES ${PROJECT_SOURCE_DIR}/python/imucal_client.py
  DESTINATION lib/python3/dist-packages)
