# libqp: dense convex QP (active set, warm start) and group-sparse selection.
softgrasp_add_library(qp
  SOURCES src/active_set_solver.cpp src/dense_linalg.cpp src/group_selection.cpp src/kkt_check.cpp src/status.cpp
  PUBLIC softgrasp::core Eigen3::Eigen)

if(SOFTGRASP_BUILD_TESTS)
  softgrasp_add_tests(NAME libqp_tests LABELS libqp
    SOURCES test/active_set_contract_test.cpp test/active_set_kkt_test.cpp test/active_set_reference_test.cpp
            test/group_selection_test.cpp
    LIBS softgrasp::qp fmt::fmt)
endif()

if(SOFTGRASP_BUILD_BENCHMARKS)
  add_executable(libqp_bench bench/qp_bench.cpp bench/selection_bench.cpp)
  target_link_libraries(libqp_bench PRIVATE softgrasp::qp benchmark::benchmark_main fmt::fmt softgrasp_warnings)
endif()
