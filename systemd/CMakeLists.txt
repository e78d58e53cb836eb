# Service-manager integration: units, sysusers, udev rules and the example configuration, the
# install layout they need, and the Debian package. Added last from the top level, so that
# every install rule exists before CPack is included.

include(${CMAKE_CURRENT_LIST_DIR}/ServiceLayout.cmake)

configure_file(install_service_files.cmake.in install_service_files.cmake @ONLY)
install(SCRIPT ${CMAKE_CURRENT_BINARY_DIR}/install_service_files.cmake)

# The Debian package: everything installed above and by the programs' own install rules.
find_program(IMUCAL_DPKG_SHLIBDEPS dpkg-shlibdeps)
find_program(IMUCAL_DPKG dpkg)
set(IMUCAL_PACKAGE_MAINTAINER "imucald maintainers <imucald@example.org>" CACHE STRING
  "Maintainer field of the Debian package")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME imucald)
set(CPACK_PACKAGE_VENDOR imucald)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "live calibration of MEMS gyroscopes (daemon and tools)")
set(CPACK_PACKAGE_DESCRIPTION "imucald reads IMUs over serial, hidraw and SocketCAN and keeps \
estimating each gyroscope's scale factors and offsets while the device is used. It runs as a \
hardened systemd service and serves the results as JSON-RPC on a Unix socket. The package also \
holds imucalctl (socket client) and imucal (offline replay, simulation and decoding).")
set(CPACK_PACKAGE_CONTACT "${IMUCAL_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_INSTALL_PREFIX /usr)
# Installs with DESTDIR, so the absolute service directories land in the package as they are.
set(CPACK_SET_DESTDIR ON)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${IMUCAL_PACKAGE_MAINTAINER}")
if(IMUCAL_DPKG)
  execute_process(COMMAND ${IMUCAL_DPKG} --print-architecture
    OUTPUT_VARIABLE CPACK_DEBIAN_PACKAGE_ARCHITECTURE OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()
# Libraries from dpkg-shlibdeps; systemd-sysusers for the service account (postinst); procps
# for /bin/kill (ExecReload=).
if(IMUCAL_DPKG_SHLIBDEPS)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
else()
  message(WARNING "dpkg-shlibdeps not found (package dpkg-dev): the .deb lists no library dependencies")
endif()
set(CPACK_DEBIAN_PACKAGE_DEPENDS "systemd | systemd-standalone-sysusers, procps")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "udev")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
  ${CMAKE_CURRENT_SOURCE_DIR}/debian/postinst
  ${CMAKE_CURRENT_SOURCE_DIR}/debian/prerm
  ${CMAKE_CURRENT_SOURCE_DIR}/debian/postrm
  ${CMAKE_CURRENT_SOURCE_DIR}/debian/conffiles)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_OUTPUT_FILE_PREFIX ${PROJECT_BINARY_DIR}/packages)
include(CPack)
