# drivers/can: the CAN transport under CANopen. One interface (CanChannel),
# two backends: the in-process virtual bus (the mock, with the simulated
# drives as nodes) and SocketCAN (README.md: the design of the SocketCAN
# backend, its time stamps and the trace format).
find_package(PkgConfig REQUIRED)
pkg_check_modules(SOCKETCAN REQUIRED IMPORTED_TARGET libsocketcan)

softgrasp_add_library(can
  SOURCES src/can_frame.cpp src/can_link.cpp src/error_frame.cpp src/interface_name.cpp src/socket_api.cpp
          src/socketcan_channel.cpp src/socketcan_frame.cpp src/trace.cpp src/virtual_bus.cpp
  PUBLIC softgrasp::core
  PRIVATE PkgConfig::SOCKETCAN)

# The check of the SocketCAN backend on a real kernel (can_socketcan_check
# <interface>) needs AF_CAN and a vcan0 interface: the QEMU test guest has
# them, this build machine does not. It is always built with the tests and
# registered as a ctest (label vcan_guest) only when asked for.
option(SOFTGRASP_VCAN_GUEST_TESTS "Register the tests that need SocketCAN and vcan0 (the test guest)" OFF)

if(SOFTGRASP_BUILD_TESTS)
  # The check's logic, shared by the program and its unit test (over an emulated vcan).
  add_library(can_socketcan_check_lib STATIC test/check/socketcan_check.cpp)
  target_include_directories(can_socketcan_check_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/test)
  target_link_libraries(can_socketcan_check_lib PUBLIC softgrasp::can Threads::Threads PRIVATE softgrasp_warnings)

  softgrasp_add_tests(NAME can_tests LABELS can arm
    SOURCES test/virtual_bus_test.cpp test/error_frame_test.cpp test/socketcan_frame_test.cpp
            test/socketcan_channel_test.cpp test/can_link_test.cpp test/trace_test.cpp
            test/socketcan_check_test.cpp
    LIBS softgrasp::can can_socketcan_check_lib)

  add_executable(can_socketcan_check test/check/can_socketcan_check.cpp)
  target_link_libraries(can_socketcan_check PRIVATE can_socketcan_check_lib softgrasp_warnings)
  if(SOFTGRASP_VCAN_GUEST_TESTS)
    add_test(NAME can_socketcan_check_vcan0 COMMAND can_socketcan_check vcan0)
    set_tests_properties(can_socketcan_check_vcan0 PROPERTIES LABELS vcan_guest TIMEOUT 60)
  endif()
endif()
