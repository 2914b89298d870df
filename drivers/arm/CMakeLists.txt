# drivers/arm: softgrasp-arm, the CAN-bus arm and gripper driver (docs/arm.md).
softgrasp_add_library(arm
  SOURCES src/arm_bus.cpp src/arm_config_loader.cpp src/arm_cycle.cpp src/command_gate.cpp src/gripper_logic.cpp
  PUBLIC softgrasp::core softgrasp::rt softgrasp::ipc softgrasp::can softgrasp::canopen softgrasp::canopen_sim softgrasp::kinematics Eigen3::Eigen
  PRIVATE fmt::fmt)

if(SOFTGRASP_BUILD_TESTS)
  softgrasp_add_tests(NAME arm_tests LABELS arm
    SOURCES test/arm_config_loader_test.cpp test/arm_cycle_test.cpp test/command_gate_test.cpp test/gripper_logic_test.cpp
    LIBS softgrasp::arm)
endif()

# The program: the process around the cycle (bus, channels, loop thread,
# signals, sd_notify) and the command line.
add_executable(softgrasp-arm src/arm_driver.cpp src/main.cpp)
target_link_libraries(softgrasp-arm PRIVATE softgrasp::arm softgrasp::messages CLI11::CLI11 fmt::fmt spdlog::spdlog
                                            Threads::Threads softgrasp_warnings)
softgrasp_layer(softgrasp-arm softgrasp_arm)
install(TARGETS softgrasp-arm RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
