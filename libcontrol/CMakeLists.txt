# libcontrol: the control law, one step of the grasp-point position control
# (the step QP of eq. 8 with its bounds and norm scalings). The daemon's loop
# and every simulated closed loop call this one implementation (docs/loop.md,
# "The control law").
softgrasp_add_library(control
  SOURCES src/control_law.cpp
  PUBLIC softgrasp::core softgrasp::qp Eigen3::Eigen)

if(SOFTGRASP_BUILD_TESTS)
  softgrasp_add_tests(NAME control_tests LABELS control
    SOURCES test/control_law_test.cpp
    LIBS softgrasp::control)
endif()
