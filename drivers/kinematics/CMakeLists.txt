# drivers/kinematics: the 6-DOF arm's kinematics for the arm driver: the DH
# model, forward kinematics and Jacobian, damped-least-squares IK, and the
# joint speed/acceleration limiter. README.md is the design note.
softgrasp_add_library(kinematics
  SOURCES src/arm_model.cpp src/forward_kinematics.cpp src/ik_solver.cpp src/joint_motion_limiter.cpp
          src/ur5e.cpp
  PUBLIC softgrasp::core Eigen3::Eigen)

if(SOFTGRASP_BUILD_TESTS)
  softgrasp_add_tests(NAME kinematics_tests LABELS kinematics
    SOURCES test/alloc_test.cpp test/arm_model_test.cpp test/forward_kinematics_test.cpp test/ik_solver_test.cpp
            test/joint_motion_limiter_test.cpp
    LIBS softgrasp::kinematics)
endif()

if(SOFTGRASP_BUILD_BENCHMARKS)
  add_executable(kinematics_bench bench/kinematics_bench.cpp)
  target_link_libraries(kinematics_bench PRIVATE softgrasp::kinematics benchmark::benchmark_main softgrasp_warnings)
endif()
