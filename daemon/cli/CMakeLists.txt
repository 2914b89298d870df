# softgrasp: offline command-line tools on the same libraries as the daemon.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(cli_sources AND TARGET softgrasp_fem AND TARGET softgrasp_planner)
  add_executable(softgrasp ${cli_sources})
  target_link_libraries(softgrasp PRIVATE softgrasp::fem softgrasp::planner CLI11::CLI11 spdlog::spdlog fmt::fmt
                                          softgrasp_warnings)
endif()
