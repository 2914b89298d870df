# libplanner: targets (key points, point clouds registered onto the FE
# model), the candidates' compliance, and grasp selection (paper §4.2).
softgrasp_add_library(planner
  SOURCES src/candidate_compliance.cpp src/choices.cpp src/cloud_target.cpp src/grasp_selection.cpp src/key_point_target.cpp
          src/method_choice.cpp src/registration.cpp src/target_configuration.cpp src/targets.cpp
  PUBLIC softgrasp::core softgrasp::fem softgrasp::qp softgrasp::cloud Eigen3::Eigen
  PRIVATE fmt::fmt)

if(SOFTGRASP_BUILD_TESTS)
  # Targets for the selection tests are made by the simulated world.
  softgrasp_add_tests(NAME planner_tests LABELS planner
    SOURCES test/secant_linearisation_test.cpp test/selection_baseline_test.cpp test/selection_methods_test.cpp
            test/target_cloud_test.cpp test/target_keypoints_test.cpp test/target_registration_test.cpp
            test/target_shipped_test.cpp
    LIBS softgrasp::planner softgrasp::sim softgrasp::validation fmt::fmt)
endif()

if(SOFTGRASP_BUILD_BENCHMARKS)
  add_executable(planner_bench bench/registration_bench.cpp)
  target_link_libraries(planner_bench PRIVATE softgrasp::planner benchmark::benchmark_main fmt::fmt softgrasp_warnings)
  target_compile_definitions(planner_bench PRIVATE SOFTGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
