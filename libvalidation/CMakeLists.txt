# libvalidation: what checks softgrasp against references and is never
# linked into softgraspd: the CalculiX runner (decks, jobs, .frd results),
# the §5.2 planner bench (targets, exhaustive closed-loop oracle, report)
# and the stored oracle it can re-judge from.
softgrasp_add_library(validation
  SOURCES src/bench_protocol.cpp src/bench_report.cpp src/bench_targets.cpp src/calculix.cpp src/stored_oracle.cpp
  PUBLIC softgrasp::core softgrasp::fem softgrasp::cloud softgrasp::planner softgrasp::sim Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json fmt::fmt)

if(SOFTGRASP_BUILD_TESTS)
  softgrasp_add_tests(NAME validation_tests LABELS validation planner
    SOURCES test/bench_protocol_test.cpp test/stored_oracle_test.cpp
    LIBS softgrasp::validation nlohmann_json::nlohmann_json fmt::fmt)
  # FEM against CalculiX: libfem's reference tests.
  softgrasp_add_tests(NAME calculix_tests LABELS libfem calculix
    SOURCES test/calculix_test.cpp test/fem_vs_calculix_test.cpp
    LIBS softgrasp::validation fmt::fmt)
endif()
