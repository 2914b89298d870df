# softgraspd: the control daemon (issue 5). docs/daemon.md.
# The process structure (Daemon) is a library so tests and the lead's wiring
# of the control cycle and DDS bridge build on it; main.cpp holds the CLI.
if(NOT TARGET softgrasp_fem)
  message(STATUS "softgraspd: libfem not built; skipped")
  return()
endif()
add_library(softgraspd_core STATIC src/daemon.cpp src/cell_runtime.cpp src/planning_worker.cpp)
target_include_directories(softgraspd_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(softgraspd_core
  PUBLIC softgrasp::rt softgrasp::fem softgrasp::messages softgrasp::loop softgrasp::dds softgrasp::planner softgrasp::ipc
  PRIVATE fmt::fmt spdlog::spdlog Threads::Threads softgrasp_warnings)

add_executable(softgraspd src/main.cpp)
target_link_libraries(softgraspd PRIVATE softgraspd_core CLI11::CLI11 fmt::fmt spdlog::spdlog softgrasp_warnings)

if(SOFTGRASP_BUILD_TESTS)
  # Process-spawning tests: the daemon binary under test via SOFTGRASPD_PATH.
  softgrasp_add_tests(NAME softgraspd_tests LABELS daemon e2e TIMEOUT 120
                      SOURCES test/softgraspd_test.cpp LIBS fmt::fmt)
  target_compile_definitions(softgraspd_tests PRIVATE SOFTGRASPD_PATH="$<TARGET_FILE:softgraspd>")
  add_dependencies(softgraspd_tests softgraspd)
  # The planning thread in process (goals → cycles, cloud goals, rejections).
  softgrasp_add_tests(NAME planning_worker_tests LABELS daemon TIMEOUT 120
                      SOURCES test/planning_worker_test.cpp LIBS softgraspd_core softgrasp::planner fmt::fmt)
endif()

# systemd units: `systemd-analyze verify` on copies with the ExecStart paths
# resolved to this build (systemd/verify-units.sh explains the flags).
find_program(SYSTEMD_ANALYZE systemd-analyze)
if(SOFTGRASP_BUILD_TESTS AND SYSTEMD_ANALYZE)
  add_test(NAME systemd_units_verify
           COMMAND ${PROJECT_SOURCE_DIR}/systemd/verify-units.sh ${PROJECT_SOURCE_DIR}/systemd
                   $<TARGET_FILE:softgraspd> ${CMAKE_CURRENT_BINARY_DIR}/systemd-verify)
  set_tests_properties(systemd_units_verify PROPERTIES LABELS "daemon;systemd" TIMEOUT 60)
endif()
