add_subdirectory(planner)
add_subdirectory(cli)
