# drivers/canopen: a CANopen master for the arm driver (CiA 301: NMT, SDO
# client, PDO configuration, SYNC, heartbeat and EMCY consumers; CiA 402:
# the drive state machine, cyclic synchronous position), on a can::CanChannel.
# README.md beside this file is the design note.
softgrasp_add_library(canopen
  SOURCES src/protocol.cpp src/sdo_client.cpp src/sdo_session.cpp src/cia402_drive.cpp src/pdo.cpp src/nmt.cpp src/emcy.cpp src/master.cpp src/units.cpp src/boot.cpp
  PUBLIC softgrasp::core softgrasp::can)

if(SOFTGRASP_BUILD_TESTS)
  softgrasp_add_tests(NAME canopen_tests LABELS canopen arm
    SOURCES test/protocol_test.cpp test/sdo_test.cpp test/cia402_drive_test.cpp test/pdo_test.cpp test/nmt_emcy_test.cpp test/master_test.cpp test/boot_test.cpp
    LIBS softgrasp::canopen)
endif()

if(SOFTGRASP_BUILD_BENCHMARKS)
  add_executable(canopen_bench bench/canopen_bench.cpp)
  target_link_libraries(canopen_bench PRIVATE softgrasp::canopen benchmark::benchmark_main softgrasp_warnings)
endif()
