# canopen_sim_responder: the simulated drives and gripper on a SocketCAN
# interface (the vcan test guest's vcan0, or a bench's can0).
add_executable(canopen_sim_responder canopen_sim_responder.cpp)
target_link_libraries(canopen_sim_responder PRIVATE softgrasp::canopen_sim softgrasp_warnings)
