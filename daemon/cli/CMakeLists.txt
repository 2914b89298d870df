# softgrasp: the command-line tools (mesh-info, solve, plan, simulate, bench,
# and goal/cmd/monitor over DDS) on the same libraries as the daemon.
add_executable(softgrasp
  src/bench_command.cpp src/cmd_command.cpp src/command_errors.cpp src/data_dir.cpp src/goal_command.cpp
  src/main.cpp src/mesh_info_command.cpp src/monitor_command.cpp src/option_range.cpp src/output_file.cpp
  src/plan_command.cpp src/simulate_command.cpp src/solve_command.cpp src/target_input.cpp)
target_link_libraries(softgrasp PRIVATE softgrasp::core softgrasp::fem softgrasp::planner softgrasp::sim
                                        softgrasp::validation softgrasp::config softgrasp::dds CLI11::CLI11
                                        nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt softgrasp_warnings)
softgrasp_layer(softgrasp cli)
install(TARGETS softgrasp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Its data (the plot script of bench planner) is found relative to the
# executable (src/data_dir.hpp); the build tree mirrors the installed layout.
softgrasp_mirror_data_dir(softgrasp)

if(SOFTGRASP_BUILD_TESTS)
  # Run the built `softgrasp` and check exit codes, JSON and the files it writes.
  softgrasp_add_tests(NAME cli_tests LABELS cli TIMEOUT 300
    SOURCES test/cli_test.cpp
    LIBS softgrasp::validation nlohmann_json::nlohmann_json fmt::fmt)
  target_compile_definitions(cli_tests PRIVATE SOFTGRASP_BINARY="$<TARGET_FILE:softgrasp>"
                                               SOFTGRASP_CLI_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}"
                                               SOFTGRASP_DATA_FROM_BINDIR="${SOFTGRASP_DATA_FROM_BINDIR}")
  add_dependencies(cli_tests softgrasp)
  # The CLI's own helpers on their own: the exception-to-exit-code mapping,
  # the number ranges, the output files.
  softgrasp_add_tests(NAME cli_unit_tests LABELS cli TIMEOUT 60
    SOURCES test/cli_unit_test.cpp src/command_errors.cpp src/option_range.cpp src/output_file.cpp
    LIBS softgrasp::sim softgrasp::messages fmt::fmt)
  target_include_directories(cli_unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  # monitor / cmd / goal against a fake daemon endpoint (the DDS test peer).
  softgrasp_add_tests(NAME cli_dds_tests LABELS daemon cli e2e TIMEOUT 120
    SOURCES test/cli_dds_test.cpp
    LIBS softgrasp::dds)
  target_include_directories(cli_dds_tests PRIVATE ${PROJECT_SOURCE_DIR}/daemon/dds/test)
  target_compile_definitions(cli_dds_tests PRIVATE SOFTGRASP_BINARY="$<TARGET_FILE:softgrasp>"
                                                   DDS_TEST_PEER="$<TARGET_FILE:dds_test_peer>"
                                                   DDS_LOOPBACK_CONFIG="${PROJECT_SOURCE_DIR}/config/dds/loopback.xml")
  add_dependencies(cli_dds_tests softgrasp dds_test_peer)
endif()
