# drivers/: the driver <-> daemon contract (ipc) and the driver processes.
add_subdirectory(ipc)
add_subdirectory(kinematics)
