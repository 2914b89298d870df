# config: the cell configuration softgraspd runs with, as plain aggregates,
# and its YAML loader (validation with messages that name the key path).
softgrasp_add_library(config
  SOURCES src/cell_config_loader.cpp
  PUBLIC softgrasp::core softgrasp::messages softgrasp::planner softgrasp::rt
  PRIVATE softgrasp::ipc fmt::fmt)

if(SOFTGRASP_BUILD_TESTS)
  softgrasp_add_tests(NAME config_tests LABELS daemon config
    SOURCES test/cell_config_loader_test.cpp
    LIBS softgrasp::config)
endif()
