# drivers/: the driver <-> daemon contract (ipc), the CAN transport and the
# CANopen master, the arm's kinematics, and the driver processes.
add_subdirectory(ipc)
add_subdirectory(can)
add_subdirectory(canopen)
add_subdirectory(canopen_sim)
add_subdirectory(kinematics)
add_subdirectory(arm)
