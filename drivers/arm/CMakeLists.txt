# drivers/arm: softgrasp-arm, the CAN-bus arm and gripper driver (docs/arm.md).
softgrasp_add_library(arm
  SOURCES src/arm_config_loader.cpp
  PUBLIC softgrasp::core softgrasp::rt
  PRIVATE softgrasp::ipc fmt::fmt)

if(SOFTGRASP_BUILD_TESTS)
  softgrasp_add_tests(NAME arm_tests LABELS arm
    SOURCES test/arm_config_loader_test.cpp
    LIBS softgrasp::arm)
endif()
