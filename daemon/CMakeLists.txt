# daemon/: softgraspd's libraries (samples, cell config, realtime runtime,
# control cycle, DDS), the daemon itself and the `softgrasp` CLI, in
# dependency order.
add_subdirectory(messages)
add_subdirectory(rt)
add_subdirectory(config)
add_subdirectory(loop)
add_subdirectory(dds)
add_subdirectory(softgraspd)
add_subdirectory(cli)
