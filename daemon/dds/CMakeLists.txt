# daemon/dds: thin RAII C++ over the Cyclone DDS C API, the per-topic QoS
# table, messages:: <-> idl conversions, and the DdsBridge (the daemon's
# non-RT publisher and command threads). docs/topics.md is the contract.
find_package(CycloneDDS REQUIRED)

softgrasp_add_library(dds
  SOURCES src/bridge.cpp src/conversions.cpp src/endpoint.cpp src/errors.cpp src/participant.cpp
          src/sample_text.cpp src/topic_qos.cpp src/wakeup.cpp
  PUBLIC softgrasp::core softgrasp::idl softgrasp::messages CycloneDDS::ddsc Threads::Threads
  PRIVATE fmt::fmt)

# The loopback config every test, the demo and CI use.
set(SOFTGRASP_DDS_LOOPBACK_CONFIG "${PROJECT_SOURCE_DIR}/config/dds/loopback.xml")

if(SOFTGRASP_BUILD_TESTS)
  # Plays the other process in the two-process tests (and the fake daemon
  # for the CLI tests); located via DDS_TEST_PEER.
  add_executable(dds_test_peer test/peer/dds_test_peer.cpp)
  target_link_libraries(dds_test_peer PRIVATE softgrasp::dds softgrasp_warnings)

  softgrasp_add_tests(NAME dds_tests LABELS daemon dds TIMEOUT 120
    SOURCES test/unit/bridge_test.cpp test/unit/conversions_test.cpp test/unit/endpoint_test.cpp
            test/unit/no_allocation_test.cpp test/unit/participant_test.cpp test/unit/sample_text_test.cpp
    LIBS softgrasp::dds)
  softgrasp_add_tests(NAME dds_e2e_tests LABELS daemon dds e2e TIMEOUT 120
    SOURCES test/e2e/two_process_test.cpp
    LIBS softgrasp::dds)
  foreach(t dds_tests dds_e2e_tests)
    target_compile_definitions(${t} PRIVATE DDS_TEST_PEER="$<TARGET_FILE:dds_test_peer>"
                                            DDS_LOOPBACK_CONFIG="${SOFTGRASP_DDS_LOOPBACK_CONFIG}")
    add_dependencies(${t} dds_test_peer)
  endforeach()
endif()

if(SOFTGRASP_BUILD_BENCHMARKS)
  # Two-process ping/pong latency of tissue_state (scripts/bench-dds.sh runs
  # it beside ddsperf; figures in docs/bench/dds.md).
  add_executable(dds_latency_bench bench/dds_latency_bench.cpp)
  target_link_libraries(dds_latency_bench PRIVATE softgrasp::dds fmt::fmt softgrasp_warnings)
endif()
