# loop: softgraspd's control cycle: ControlCycle (the tick as a plain
# function) over its pieces (mode machine, safety gate, controller model,
# feature estimator, control step via libcontrol, approach, progress), the compliance snapshot
# exchange and its updater thread, and LoopIo (shm channels and in-process
# queues <-> CycleInputs/CycleOutputs). No DDS, no YAML: the daemon wires
# them (docs/loop.md).
softgrasp_add_library(loop
  SOURCES src/approach.cpp src/bounded_text.cpp src/compliance_snapshot.cpp src/compliance_updater.cpp
          src/control_cycle.cpp src/control_step.cpp src/controller_model.cpp src/cycle_commands.cpp
          src/feature_estimator.cpp src/gripper_commander.cpp src/loop_io.cpp src/mode_machine.cpp
          src/progress_monitor.cpp src/safety_gate.cpp
  PUBLIC softgrasp::core softgrasp::messages softgrasp::config softgrasp::ipc softgrasp::fem softgrasp::qp
         softgrasp::control Eigen3::Eigen Threads::Threads)

if(SOFTGRASP_BUILD_TESTS)
  # The closed-loop tests drive the cycle against the simulated world.
  softgrasp_add_tests(NAME loop_tests LABELS daemon loop
    SOURCES test/closed_loop_test.cpp test/compliance_updater_test.cpp test/control_law_shared_test.cpp
            test/cycle_alloc_test.cpp test/cycle_modes_test.cpp test/cycle_safety_test.cpp test/loop_io_test.cpp
            test/mode_machine_test.cpp
    LIBS softgrasp::loop softgrasp::sim)
endif()

if(SOFTGRASP_BUILD_BENCHMARKS)
  add_executable(loop_bench bench/loop_cycle_bench.cpp)
  target_link_libraries(loop_bench PRIVATE softgrasp::loop benchmark::benchmark_main softgrasp_warnings)
  target_compile_definitions(loop_bench PRIVATE SOFTGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
