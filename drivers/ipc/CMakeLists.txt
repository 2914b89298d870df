# drivers/ipc: the driver <-> daemon shared-memory contract (issue 5).
# docs/ipc.md is the contract; docs/bench/ipc.md has the figures.
add_library(softgrasp_ipc
  src/channel_header.cpp
  src/clock.cpp
  src/consumer_attachment.cpp
  src/errors.cpp
  src/latest_value_channel.cpp
  src/payloads.cpp
  src/producer_segment.cpp
  src/read_status.cpp
  src/ring_channel.cpp
  src/segment_name.cpp
  src/seqlock_slot.cpp
  src/shm_segment.cpp
  src/spsc_ring.cpp)
add_library(softgrasp::ipc ALIAS softgrasp_ipc)
target_include_directories(softgrasp_ipc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(softgrasp_ipc PUBLIC cxx_std_23)
# librt: shm_open lives in libc since glibc 2.34, but naming it keeps older
# toolchains linking.
target_link_libraries(softgrasp_ipc PRIVATE softgrasp_warnings rt)
set_target_properties(softgrasp_ipc PROPERTIES POSITION_INDEPENDENT_CODE ON)

if(SOFTGRASP_BUILD_TESTS)
  # The peer program plays producer or consumer in another process for the
  # multi-process tests (fork/exec); the tests find it via IPC_TEST_PEER.
  add_executable(ipc_test_peer test/peer/ipc_test_peer.cpp)
  target_include_directories(ipc_test_peer PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)
  target_link_libraries(ipc_test_peer PRIVATE softgrasp::ipc softgrasp_warnings)

  file(GLOB ipc_unit_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/unit/*.cpp)
  softgrasp_add_tests(NAME ipc_tests LABELS ipc TIMEOUT 120
                      SOURCES ${ipc_unit_tests} LIBS softgrasp::ipc Threads::Threads)

  # Multi-process tests: the peer program is located via IPC_TEST_PEER.
  file(GLOB ipc_e2e_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/e2e/*.cpp)
  softgrasp_add_tests(NAME ipc_e2e_tests LABELS ipc e2e TIMEOUT 120
                      SOURCES ${ipc_e2e_tests} LIBS softgrasp::ipc)
  file(GLOB ipc_slow_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/slow/*.cpp)
  softgrasp_add_tests(NAME ipc_slow_tests LABELS ipc e2e slow TIMEOUT 180 RUN_SERIAL
                      SOURCES ${ipc_slow_tests} LIBS softgrasp::ipc)
  foreach(t ipc_e2e_tests ipc_slow_tests)
    if(TARGET ${t})
      target_compile_definitions(${t} PRIVATE IPC_TEST_PEER="$<TARGET_FILE:ipc_test_peer>")
      add_dependencies(${t} ipc_test_peer)
    endif()
  endforeach()

endif()

if(SOFTGRASP_BUILD_BENCHMARKS)
  add_executable(ipc_bench bench/ipc_bench.cpp)
  target_link_libraries(ipc_bench PRIVATE softgrasp::ipc benchmark::benchmark_main softgrasp_warnings)
endif()
