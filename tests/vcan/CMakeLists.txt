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
