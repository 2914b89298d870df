# softgraspd: the control daemon of one cell. docs/daemon.md.
# The process (Daemon, CellRuntime, the planning thread) is a library so the
# tests build on it; main.cpp holds the command line and the exit codes.
add_library(softgrasp_daemon STATIC src/daemon.cpp src/cell_runtime.cpp src/escaped_exception.cpp
                                    src/planning_worker.cpp src/shutdown_deadline.cpp)
target_include_directories(softgrasp_daemon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(softgrasp_daemon
  PUBLIC softgrasp::core softgrasp::rt softgrasp::config softgrasp::fem softgrasp::messages softgrasp::loop
         softgrasp::dds softgrasp::planner softgrasp::ipc
  PRIVATE fmt::fmt spdlog::spdlog Threads::Threads softgrasp_warnings)
softgrasp_layer(softgrasp_daemon daemon)

add_executable(softgraspd src/main.cpp)
target_link_libraries(softgraspd PRIVATE softgrasp_daemon CLI11::CLI11 fmt::fmt spdlog::spdlog softgrasp_warnings)
softgrasp_layer(softgraspd softgraspd)
install(TARGETS softgraspd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(SOFTGRASP_BUILD_TESTS)
  # Process-spawning tests: the daemon binary under test via SOFTGRASPD_PATH.
  softgrasp_add_tests(NAME softgraspd_tests LABELS daemon e2e TIMEOUT 120
    SOURCES test/softgraspd_test.cpp
    LIBS softgrasp::ipc fmt::fmt)
  target_compile_definitions(softgraspd_tests PRIVATE SOFTGRASPD_PATH="$<TARGET_FILE:softgraspd>")
  add_dependencies(softgraspd_tests softgraspd)
  # The planning thread in process (goals -> cycles, cloud goals, rejections).
  softgrasp_add_tests(NAME planning_worker_tests LABELS daemon TIMEOUT 120
    SOURCES test/planning_worker_test.cpp
    LIBS softgrasp_daemon softgrasp::sim fmt::fmt)
  # main()'s last handler on its own.
  softgrasp_add_tests(NAME softgraspd_unit_tests LABELS daemon TIMEOUT 60
    SOURCES test/escaped_exception_test.cpp
    LIBS softgrasp_daemon)
  # The stop deadline (a forked child per case: it ends the process).
  softgrasp_add_tests(NAME shutdown_deadline_tests LABELS daemon
    SOURCES test/shutdown_deadline_test.cpp
    LIBS softgrasp_daemon)
endif()
