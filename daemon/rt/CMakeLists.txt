# rt: the realtime runtime of softgraspd: realtime setup (SCHED_FIFO,
# affinity, mlockall), the fixed-rate LoopRunner with its timing statistics,
# systemd notification and the shutdown signals. docs/daemon.md.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

softgrasp_add_library(rt
  SOURCES src/clock.cpp src/latency_histogram.cpp src/loop_runner.cpp src/periodic_schedule.cpp src/realtime.cpp
          src/shutdown_signals.cpp src/systemd_notifier.cpp src/timing_statistics.cpp
  PUBLIC softgrasp::core softgrasp::messages
  PRIVATE softgrasp::ipc fmt::fmt spdlog::spdlog PkgConfig::LIBSYSTEMD Threads::Threads)

if(SOFTGRASP_BUILD_TESTS)
  softgrasp_add_tests(NAME rt_tests LABELS daemon rt
    SOURCES test/latency_histogram_test.cpp test/loop_runner_test.cpp test/realtime_test.cpp
            test/shutdown_signals_test.cpp test/systemd_notifier_test.cpp test/watchdog_gate_test.cpp
    LIBS softgrasp::rt fmt::fmt Threads::Threads)
endif()

# The loop-timing benchmark: a plain program (long, wall-clock runs at
# 100 Hz / 500 Hz / 1 kHz), not a Google Benchmark; docs/bench/loop-timing.md.
if(SOFTGRASP_BUILD_BENCHMARKS)
  add_executable(loop_timing_bench bench/loop_timing_bench.cpp)
  target_link_libraries(loop_timing_bench PRIVATE softgrasp::rt CLI11::CLI11 fmt::fmt spdlog::spdlog
                                                  Threads::Threads softgrasp_warnings)
endif()
