# softgrasp: offline command-line tools on the same libraries as the daemon.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(cli_sources AND TARGET softgrasp_fem AND TARGET softgrasp_planner)
  add_executable(softgrasp ${cli_sources})
  target_link_libraries(softgrasp PRIVATE softgrasp::fem softgrasp::planner CLI11::CLI11 spdlog::spdlog fmt::fmt
                                          softgrasp_warnings)
  # monitor, cmd and goal speak DDS.
  target_link_libraries(softgrasp PRIVATE softgrasp::dds)
  # bench planner finds scripts/plot_planner_bench.py from anywhere.
  target_compile_definitions(softgrasp PRIVATE SOFTGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(SOFTGRASP_BUILD_TESTS)
    add_subdirectory(test)
  endif()
  # monitor / cmd / goal against a fake daemon endpoint (the DDS test peer);
  # the test source lives with the DDS tests it shares helpers with.
  if(SOFTGRASP_BUILD_TESTS AND TARGET dds_test_peer)
    softgrasp_add_tests(NAME cli_dds_tests LABELS daemon cli e2e TIMEOUT 120
                        SOURCES ${PROJECT_SOURCE_DIR}/daemon/dds/test/cli/cli_dds_test.cpp LIBS softgrasp::dds)
    target_include_directories(cli_dds_tests PRIVATE ${PROJECT_SOURCE_DIR}/daemon/dds/test)
    target_compile_definitions(cli_dds_tests PRIVATE SOFTGRASP_BINARY="$<TARGET_FILE:softgrasp>"
                                                     DDS_TEST_PEER="$<TARGET_FILE:dds_test_peer>"
                                                     DDS_LOOPBACK_CONFIG="${PROJECT_SOURCE_DIR}/config/dds/loopback.xml")
    add_dependencies(cli_dds_tests softgrasp dds_test_peer)
  endif()
endif()
