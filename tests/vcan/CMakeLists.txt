# Tests against a real Linux CAN stack in a QEMU guest (docs/vcan.md): the
# hosts here have no AF_CAN, the guest's Debian 12 kernel has, with vcan0.
include(SoftgraspVcan.cmake)

# candump logs what cansend and cangen send; the host checks the log's
# frames and format (candump -L, the format the project decodes).
softgrasp_add_vcan_test(NAME vcan_smoke SCRIPT smoke_guest.sh CHECK smoke_check.sh TIMEOUT 120)

# A program of this build, carried into the guest with its libraries: the
# raw socket features a SocketCAN backend uses (vcan_raw_probe.cpp).
add_executable(vcan_raw_probe vcan_raw_probe.cpp)
target_link_libraries(vcan_raw_probe PRIVATE softgrasp_warnings)
softgrasp_add_vcan_test(NAME vcan_raw_probe SCRIPT raw_probe_guest.sh PROGRAMS vcan_raw_probe TIMEOUT 120)

# The harness's own failure paths: a missing kernel, a failing and a hung
# guest, a wrong candump log (expect_failures.sh). Two boots, one of them
# held to its 15 s timeout.
add_test(NAME vcan_harness_failures COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/expect_failures.sh ${SOFTGRASP_VCAN_WORK})
math(EXPR _vcan_failures_timeout "120 * ${SOFTGRASP_TEST_TIMEOUT_FACTOR}")
set_tests_properties(vcan_harness_failures PROPERTIES LABELS vcan RUN_SERIAL TRUE TIMEOUT ${_vcan_failures_timeout})

# The SocketCAN backend (drivers/can) on the kernel's CAN_RAW and vcan:
# can_socketcan_check on vcan0 with candump -L -e recording beside it, then
# the recording decoded by the check's own expectations (socketcan_guest.sh).
softgrasp_add_vcan_test(NAME can_socketcan_vcan SCRIPT socketcan_guest.sh PROGRAMS can_socketcan_check TIMEOUT 120)
