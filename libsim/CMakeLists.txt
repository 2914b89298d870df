# libsim: the simulated world (a forward nonlinear FE tissue), synthetic
# targets, and the closed loop that drives the world with the controller
# (paper §5.2), with its re-ranking of a plan (refinement).
softgrasp_add_library(sim
  SOURCES src/closed_loop.cpp src/refinement.cpp src/synthetic_target.cpp
  PUBLIC softgrasp::core softgrasp::fem softgrasp::qp softgrasp::cloud softgrasp::planner softgrasp::control Eigen3::Eigen
  PRIVATE fmt::fmt)

if(SOFTGRASP_BUILD_TESTS)
  softgrasp_add_tests(NAME sim_tests LABELS sim planner
    SOURCES test/closed_loop_control_test.cpp
    LIBS softgrasp::sim fmt::fmt)
endif()
