# loop: softgraspd's control cycle as a library (issue 5): ControlCycle (the
# tick as a plain function), the mode machine, the safety checks, the
# compliance snapshot exchange and its updater thread, and LoopIo (shm
# channels and in-process queues <-> CycleInputs/CycleOutputs). No DDS, no
# YAML: the daemon wires them (docs/loop.md).
add_library(softgrasp_loop
  src/bounded_text.cpp
  src/compliance_snapshot.cpp
  src/compliance_updater.cpp
  src/control_cycle.cpp
  src/control_law.cpp
  src/cycle_approach.cpp
  src/cycle_commands.cpp
  src/cycle_safety.cpp
  src/loop_io.cpp
  src/mode_machine.cpp)
add_library(softgrasp::loop ALIAS softgrasp_loop)
target_include_directories(softgrasp_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                          PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
find_package(Threads REQUIRED)
target_link_libraries(softgrasp_loop
  PUBLIC softgrasp::messages softgrasp::ipc softgrasp::fem softgrasp::qp Eigen3::Eigen Threads::Threads
  PRIVATE softgrasp_warnings)

if(SOFTGRASP_BUILD_TESTS)
  file(GLOB loop_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/*.cpp)
  softgrasp_add_tests(NAME loop_tests LABELS daemon loop SOURCES ${loop_tests}
                      LIBS softgrasp::loop softgrasp::planner)
endif()

if(SOFTGRASP_BUILD_BENCHMARKS)
  add_executable(loop_bench bench/loop_cycle_bench.cpp)
  target_link_libraries(loop_bench PRIVATE softgrasp::loop softgrasp::planner benchmark::benchmark_main softgrasp_warnings)
  target_compile_definitions(loop_bench PRIVATE SOFTGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
