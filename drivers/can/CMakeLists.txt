# drivers/can: the CAN transport under CANopen. One interface (CanChannel),
# two backends: the in-process virtual bus (the mock, with the simulated
# drives as nodes) and SocketCAN.
softgrasp_add_library(can
  SOURCES src/can_frame.cpp src/virtual_bus.cpp
  PUBLIC softgrasp::core)

if(SOFTGRASP_BUILD_TESTS)
  softgrasp_add_tests(NAME can_tests LABELS can arm
    SOURCES test/virtual_bus_test.cpp
    LIBS softgrasp::can)
endif()
