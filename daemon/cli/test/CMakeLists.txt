# CLI tests: run the built `softgrasp` binary (path passed as a compile
# definition) and check exit codes, JSON and the files it writes.
softgrasp_add_tests(NAME cli_tests LABELS cli SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.cpp LIBS softgrasp::planner fmt::fmt TIMEOUT 300)
if(TARGET cli_tests)
  target_compile_definitions(cli_tests PRIVATE SOFTGRASP_BINARY="$<TARGET_FILE:softgrasp>"
                                               SOFTGRASP_CLI_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  add_dependencies(cli_tests softgrasp)
endif()
