# The real-kernel tests (docs/real_kernel_tests.md): Debian's own kernel boots under qemu (TCG)
# and runs the build's imucald on vcan interfaces and on uhid devices. One guest boot runs every
# scenario. Exit code 77 (skip, with the reason printed) only where qemu cannot start.
add_test(NAME realkernel.socketcan_and_hidraw
  COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/run_realkernel.sh ${PROJECT_BINARY_DIR})
set_tests_properties(realkernel.socketcan_and_hidraw PROPERTIES
  SKIP_RETURN_CODE 77 TIMEOUT 540 LABELS realkernel)
