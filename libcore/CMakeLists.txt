# libcore: what every library shares: the exception root (InputError vs
# SystemError) and the invariant check, text-file reading and line scanning,
# the YAML reader of the loaders, and "did you mean" hints.
softgrasp_add_library(core SOURCES src/error.cpp src/line_scanner.cpp src/spelling.cpp src/text.cpp src/yaml_reader.cpp
  PUBLIC yaml-cpp
  PRIVATE fmt::fmt)

if(SOFTGRASP_BUILD_TESTS)
  softgrasp_add_tests(NAME core_tests LABELS core
    SOURCES test/line_scanner_test.cpp test/spelling_test.cpp test/text_test.cpp test/yaml_reader_test.cpp
    LIBS softgrasp::core)
endif()
