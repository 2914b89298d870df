# drivers/canopen_sim: simulated CiA 402 drives (the arm's joints and the
# gripper) as nodes of the virtual CAN bus: the devices of the arm driver's
# mock backend and of the hardware-in-the-loop cell.
softgrasp_add_library(canopen_sim
  SOURCES src/object_dictionary.cpp src/sdo_server.cpp src/motion.cpp src/simulated_drive.cpp
          src/simulated_gripper.cpp
  PUBLIC softgrasp::core softgrasp::can softgrasp::canopen)

add_subdirectory(tools)

if(SOFTGRASP_BUILD_TESTS)
  softgrasp_add_tests(NAME canopen_sim_tests LABELS canopen_sim arm
    SOURCES test/nmt_test.cpp test/sdo_test.cpp test/pdo_test.cpp test/cia402_test.cpp test/motion_test.cpp test/fault_injection_test.cpp
            test/gripper_test.cpp
    LIBS softgrasp::canopen_sim)
endif()

if(SOFTGRASP_BUILD_BENCHMARKS)
  add_executable(canopen_sim_bench bench/canopen_sim_bench.cpp)
  target_link_libraries(canopen_sim_bench PRIVATE softgrasp::canopen_sim benchmark::benchmark_main softgrasp_warnings)
endif()
