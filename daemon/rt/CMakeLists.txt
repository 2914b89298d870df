# daemon/rt: the realtime runtime of softgraspd (issue 5): cell config
# loading, realtime setup (SCHED_FIFO, affinity, mlockall), the fixed-rate
# LoopRunner with its timing statistics, systemd notification and the
# shutdown signals. docs/daemon.md describes the config and the policies.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

add_library(softgrasp_rt
  src/cell_config_loader.cpp
  src/clock.cpp
  src/latency_histogram.cpp
  src/loop_runner.cpp
  src/periodic_schedule.cpp
  src/realtime.cpp
  src/shutdown_signals.cpp
  src/systemd_notifier.cpp
  src/timing_statistics.cpp
  src/yaml_reader.cpp)
add_library(softgrasp::rt ALIAS softgrasp_rt)
target_include_directories(softgrasp_rt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                        PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(softgrasp_rt PUBLIC cxx_std_23)
target_link_libraries(softgrasp_rt
  PUBLIC softgrasp::messages
  PRIVATE yaml-cpp fmt::fmt spdlog::spdlog PkgConfig::LIBSYSTEMD Threads::Threads softgrasp_warnings)

if(SOFTGRASP_BUILD_TESTS)
  file(GLOB rt_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/*.cpp)
  softgrasp_add_tests(NAME rt_tests LABELS daemon rt SOURCES ${rt_tests}
                      LIBS softgrasp::rt fmt::fmt Threads::Threads)
endif()

# The loop-timing benchmark: a plain program (long, wall-clock runs at
# 100 Hz / 500 Hz / 1 kHz), not a Google Benchmark; docs/bench/loop-timing.md.
if(SOFTGRASP_BUILD_BENCHMARKS)
  add_executable(loop_timing_bench bench/loop_timing_bench.cpp)
  target_link_libraries(loop_timing_bench PRIVATE softgrasp::rt CLI11::CLI11 fmt::fmt spdlog::spdlog
                                                  Threads::Threads softgrasp_warnings)
endif()
