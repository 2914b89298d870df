# End-to-end tests of softgraspd: the daemon, cell_sim_peer playing camera
# and arm on shm (a Neo-Hookean world; one process, or two with --role),
# and the test as the DDS operator on loopback. docs/daemon.md, "End-to-end tests".
add_executable(cell_sim_peer cell_sim_peer.cpp)
target_link_libraries(cell_sim_peer PRIVATE softgrasp::sim softgrasp::ipc fmt::fmt Threads::Threads softgrasp_warnings)

softgrasp_add_tests(NAME cell_e2e_tests LABELS daemon e2e TIMEOUT 120 RUN_SERIAL
  SOURCES cell_e2e_test.cpp
  LIBS softgrasp::dds softgrasp::planner softgrasp::ipc)
target_include_directories(cell_e2e_tests PRIVATE ${PROJECT_SOURCE_DIR}/daemon/dds/test)
target_compile_definitions(cell_e2e_tests PRIVATE SOFTGRASPD_PATH="$<TARGET_FILE:softgraspd>"
                                                  CELL_SIM_PEER_PATH="$<TARGET_FILE:cell_sim_peer>"
                                                  SOFTGRASP_ARM_PATH="$<TARGET_FILE:softgrasp-arm>")
add_dependencies(cell_e2e_tests softgraspd cell_sim_peer softgrasp-arm)
