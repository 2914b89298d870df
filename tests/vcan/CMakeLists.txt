# Tests against a real Linux CAN stack in a QEMU guest (docs/vcan.md): the
# hosts here have no AF_CAN, the guest's Debian 12 kernel has, with vcan0.
include(SoftgraspVcan.cmake)
# Sourced by the guest scripts that record with candump (wait_for, candump_bound).
set(guest_lib ${CMAKE_CURRENT_SOURCE_DIR}/guest_lib.sh=/vcan/guest_lib.sh)

# candump logs what cansend and cangen send; the host checks the log's
# frames and format (candump -L, the format the project decodes).
softgrasp_add_vcan_test(NAME vcan_smoke SCRIPT smoke_guest.sh CHECK smoke_check.sh FILES ${guest_lib} TIMEOUT 120)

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
# can_socketcan_check on vcan0 with candump -L recording beside it, then
# the recording decoded by the check's own expectations; then, in the same
# boot, socketcan_link_probe: libsocketcan on vcan0, the interface set down
# and deleted under an open channel (socketcan_guest.sh).
add_executable(socketcan_link_probe socketcan_link_probe.cpp)
target_link_libraries(socketcan_link_probe PRIVATE softgrasp::can softgrasp_warnings)
softgrasp_add_vcan_test(NAME can_socketcan_vcan SCRIPT socketcan_guest.sh
                        PROGRAMS can_socketcan_check socketcan_link_probe FILES ${guest_lib} TIMEOUT 120)

# The arm's CANopen traffic on both backends (canopen_scenario.hpp): in the
# guest, canopen_vcan_master boots and cycles the simulated drives of
# canopen_sim_responder over vcan0 with candump recording, and the host
# checks the recording frame by frame (canopen_vcan_guest.sh,
# canopen_vcan_master --check-trace); on the host, the same master and drives on the
# VirtualBus pass the same check (canopen_trace_test.cpp).
add_library(canopen_vcan_scenario STATIC canopen_scenario.cpp)
target_include_directories(canopen_vcan_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(canopen_vcan_scenario PUBLIC softgrasp::canopen softgrasp::can PRIVATE softgrasp_warnings)

add_executable(canopen_vcan_master canopen_vcan_master.cpp)
target_link_libraries(canopen_vcan_master PRIVATE canopen_vcan_scenario softgrasp_warnings)

softgrasp_add_tests(NAME canopen_vcan_trace_tests LABELS canopen_sim arm
  SOURCES canopen_trace_test.cpp
  LIBS canopen_vcan_scenario softgrasp::canopen_sim)

# The host's check of the guest's recording: the host-built master's
# --check-trace, at the period the guest ran (it leaves it in period_us).
# QEMU at nice 19 on a loaded host loses its CPU for tens of ms at times
# (largest SYNC gaps measured: 6.7 to 17.9 ms in eight runs at the 4 ms period).
set(SOFTGRASP_CANOPEN_VCAN_MAX_SYNC_GAP_US 50000)
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/canopen_vcan_check.sh
  CONTENT "#!/bin/sh\nset -eu\nexec '$<TARGET_FILE:canopen_vcan_master>' --check-trace \"$1/canopen_vcan.log\" --period-us \"$(cat \"$1/period_us\")\" --max-sync-gap-us ${SOFTGRASP_CANOPEN_VCAN_MAX_SYNC_GAP_US}\n"
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
softgrasp_add_vcan_test(NAME canopen_vcan SCRIPT canopen_vcan_guest.sh CHECK ${CMAKE_CURRENT_BINARY_DIR}/canopen_vcan_check.sh
                        PROGRAMS canopen_sim_responder canopen_vcan_master FILES ${guest_lib} TIMEOUT 120)

# A candump recording of can_socketcan_check in the guest (Linux 6.1, vcan0),
# decoded on the host by the check's expectations: the real kernel's log,
# next to the generated one in drivers/can/test/data.
add_test(NAME can_socketcan_guest_recording
         COMMAND can_socketcan_check --trace ${CMAKE_CURRENT_SOURCE_DIR}/data/socketcan_check_guest.log)
set_tests_properties(can_socketcan_guest_recording PROPERTIES LABELS can TIMEOUT 60)
