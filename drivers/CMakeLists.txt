# drivers/: the driver <-> daemon contract (ipc) and the driver processes.
add_subdirectory(ipc)
add_subdirectory(can)
add_subdirectory(canopen)
add_subdirectory(canopen_sim)
