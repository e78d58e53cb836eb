# Where systemd and udev read the service's files (systemd.pc, udev.pc), with Debian's layout
# as the fallback. These apply to `--prefix /usr`, the system layout; below any other prefix
# the same tree is used (systemd, systemd-sysusers and udev also search /usr/local/lib).
# Included by systemd/CMakeLists.txt (install rules) and tests/service (expected paths).
include_guard(GLOBAL)
find_package(PkgConfig REQUIRED)

pkg_get_variable(_imucal_unitdir systemd systemdsystemunitdir)
pkg_get_variable(_imucal_sysusersdir systemd sysusersdir)
pkg_get_variable(_imucal_udevdir udev udevdir)
if(NOT _imucal_unitdir)
  set(_imucal_unitdir /lib/systemd/system)
endif()
if(NOT _imucal_sysusersdir)
  set(_imucal_sysusersdir /usr/lib/sysusers.d)
endif()
if(NOT _imucal_udevdir)
  set(_imucal_udevdir /lib/udev)
endif()
set(IMUCAL_SYSTEMD_UNITDIR "${_imucal_unitdir}" CACHE PATH "systemd system unit directory")
set(IMUCAL_SYSUSERSDIR "${_imucal_sysusersdir}" CACHE PATH "sysusers.d directory")
set(IMUCAL_UDEVRULESDIR "${_imucal_udevdir}/rules.d" CACHE PATH "udev rules directory")
