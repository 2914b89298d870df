# drivers/ipc: the driver <-> daemon shared-memory contract.
# docs/ipc.md is the contract; docs/bench/ipc.md has the figures.
# librt: shm_open lives in libc since glibc 2.34, but naming it keeps older
# toolchains linking.
softgrasp_add_library(ipc
  SOURCES src/channel_header.cpp src/clock.cpp src/consumer_attachment.cpp src/errors.cpp
          src/latest_value_channel.cpp src/payloads.cpp src/producer_segment.cpp src/read_status.cpp
          src/ring_channel.cpp src/segment_name.cpp src/seqlock_slot.cpp src/shm_segment.cpp src/spsc_ring.cpp
  PUBLIC softgrasp::core
  PRIVATE rt)

if(SOFTGRASP_BUILD_TESTS)
  # The peer program plays producer or consumer in another process for the
  # multi-process tests (fork/exec); the tests find it via IPC_TEST_PEER.
  add_executable(ipc_test_peer test/peer/ipc_test_peer.cpp)
  target_include_directories(ipc_test_peer PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)
  target_link_libraries(ipc_test_peer PRIVATE softgrasp::ipc softgrasp_warnings)

  softgrasp_add_tests(NAME ipc_tests LABELS ipc TIMEOUT 120
    SOURCES test/unit/alloc_test.cpp test/unit/api_example_test.cpp test/unit/channel_header_test.cpp
            test/unit/errors_test.cpp test/unit/incompatible_test.cpp test/unit/latest_value_test.cpp
            test/unit/payloads_test.cpp test/unit/ring_test.cpp test/unit/segment_name_test.cpp
            test/unit/shm_segment_test.cpp test/unit/thread_stress_test.cpp
    LIBS softgrasp::ipc Threads::Threads)

  # Multi-process tests: the peer program is located via IPC_TEST_PEER.
  softgrasp_add_tests(NAME ipc_e2e_tests LABELS ipc e2e TIMEOUT 120
    SOURCES test/e2e/layout_mismatch_test.cpp test/e2e/ring_e2e_test.cpp
    LIBS softgrasp::ipc)
  softgrasp_add_tests(NAME ipc_slow_tests LABELS ipc e2e slow TIMEOUT 180 RUN_SERIAL
    SOURCES test/slow/crash_restart_test.cpp test/slow/stress_test.cpp
    LIBS softgrasp::ipc)
  foreach(t ipc_e2e_tests ipc_slow_tests)
    target_compile_definitions(${t} PRIVATE IPC_TEST_PEER="$<TARGET_FILE:ipc_test_peer>")
    add_dependencies(${t} ipc_test_peer)
  endforeach()

endif()

if(SOFTGRASP_BUILD_BENCHMARKS)
  add_executable(ipc_bench bench/ipc_bench.cpp)
  target_link_libraries(ipc_bench PRIVATE softgrasp::ipc benchmark::benchmark_main softgrasp_warnings)
endif()
