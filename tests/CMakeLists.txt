# Cross-process and whole-tree tests.
add_subdirectory(e2e)
