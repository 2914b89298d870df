# daemon/dds: thin RAII C++ over the Cyclone DDS C API, the per-topic QoS
# table, messages:: <-> idl conversions, and the DdsBridge (the daemon's
# non-RT publisher and command threads). docs/topics.md is the contract.
find_package(CycloneDDS REQUIRED)

add_library(softgrasp_dds
  src/bridge.cpp
  src/conversions.cpp
  src/endpoint.cpp
  src/errors.cpp
  src/participant.cpp
  src/sample_text.cpp
  src/topic_qos.cpp
  src/wakeup.cpp)
add_library(softgrasp::dds ALIAS softgrasp_dds)
target_include_directories(softgrasp_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(softgrasp_dds PUBLIC softgrasp::idl softgrasp::messages CycloneDDS::ddsc Threads::Threads
                                    PRIVATE fmt::fmt softgrasp_warnings)
set_target_properties(softgrasp_dds PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The loopback config every test, the demo and CI use.
set(SOFTGRASP_DDS_LOOPBACK_CONFIG "${PROJECT_SOURCE_DIR}/config/dds/loopback.xml")

if(SOFTGRASP_BUILD_TESTS)
  # Plays the other process in the two-process tests (and the fake daemon
  # for the CLI tests); located via DDS_TEST_PEER.
  add_executable(dds_test_peer test/peer/dds_test_peer.cpp)
  target_link_libraries(dds_test_peer PRIVATE softgrasp::dds softgrasp_warnings)

  file(GLOB dds_unit_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/unit/*.cpp)
  softgrasp_add_tests(NAME dds_tests LABELS daemon dds TIMEOUT 120
                      SOURCES ${dds_unit_tests} LIBS softgrasp::dds)
  file(GLOB dds_e2e_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/e2e/*.cpp)
  softgrasp_add_tests(NAME dds_e2e_tests LABELS daemon dds e2e TIMEOUT 120
                      SOURCES ${dds_e2e_tests} LIBS softgrasp::dds)
  foreach(t dds_tests dds_e2e_tests)
    if(TARGET ${t})
      target_compile_definitions(${t} PRIVATE DDS_TEST_PEER="$<TARGET_FILE:dds_test_peer>"
                                              DDS_LOOPBACK_CONFIG="${SOFTGRASP_DDS_LOOPBACK_CONFIG}")
      add_dependencies(${t} dds_test_peer)
    endif()
  endforeach()
endif()

if(SOFTGRASP_BUILD_BENCHMARKS)
  # Two-process ping/pong latency of tissue_state (scripts/bench-dds.sh runs
  # it beside ddsperf; figures in docs/bench/dds.md).
  add_executable(dds_latency_bench bench/dds_latency_bench.cpp)
  target_link_libraries(dds_latency_bench PRIVATE softgrasp::dds fmt::fmt softgrasp_warnings)
endif()
