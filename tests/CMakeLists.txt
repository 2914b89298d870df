# Cross-process and whole-tree tests.
add_subdirectory(e2e)
add_subdirectory(fuzz)
add_subdirectory(install)
add_subdirectory(layering)
add_subdirectory(vcan)
