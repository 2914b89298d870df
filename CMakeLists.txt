cmake_minimum_required(VERSION 3.25)
project(softgrasp VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
option(SOFTGRASP_BUILD_TESTS "Build the unit and integration tests" ON)
option(SOFTGRASP_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
# The fuzz tree (tests/fuzz, docs/reliability.md "Fuzzing"): the parser
# libraries and their libFuzzer harnesses only, with clang. The `fuzz_build`
# ctest of a normal build configures one in <build>/fuzz.
option(SOFTGRASP_FUZZ_BUILD "Build only the parser libraries and their libFuzzer harnesses (clang)" OFF)

include(SoftgraspCompilerSettings)
include(SoftgraspDependencies)
include(SoftgraspLibraries)

if(SOFTGRASP_FUZZ_BUILD)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR CMAKE_CXX_COMPILER_VERSION VERSION_LESS 16)
    message(FATAL_ERROR "SOFTGRASP_FUZZ_BUILD needs clang >= 16 and its libFuzzer: -DCMAKE_CXX_COMPILER=clang++-16")
  endif()
  # clang 16 implements what libstdc++ 12's <expected> needs (conditionally
  # trivial special members, P0848) but reports __cpp_concepts 201907, below
  # the 202002 that <expected> checks for. (clang 14 has neither that nor
  # __builtin_source_location, which std::source_location needs.)
  add_compile_options("$<$<COMPILE_LANGUAGE:CXX>:-U__cpp_concepts;-D__cpp_concepts=202002L>")
  # libFuzzer's coverage in every library, ASan + UBSan (any report aborts),
  # and libstdc++'s bounds checks; configure as Debug (-O1) for Eigen's.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -D_GLIBCXX_ASSERTIONS)
  add_link_options(-fsanitize=address,undefined)
  # Every parser and what it needs, in the order of the dependency graph.
  add_subdirectory(libcore)
  add_subdirectory(libqp)
  add_subdirectory(libfem)
  add_subdirectory(libcloud)
  add_subdirectory(libplanner)
  add_subdirectory(idl)
  add_subdirectory(drivers/ipc)
  add_subdirectory(daemon/messages)
  add_subdirectory(daemon/rt)
  add_subdirectory(daemon/config)
  add_subdirectory(daemon/dds)
  add_subdirectory(tests/fuzz)
  softgrasp_check_layers()
  return()
endif()

include(SoftgraspInstall)

if(SOFTGRASP_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
  add_subdirectory(tests/support)
endif()

# In the order of the dependency graph (docs/design.md, "Layout"): each
# folder uses only folders above it.
add_subdirectory(libcore)
add_subdirectory(libqp)
add_subdirectory(libfem)
add_subdirectory(libcloud)
add_subdirectory(libplanner)
add_subdirectory(libcontrol)
add_subdirectory(libsim)
add_subdirectory(libvalidation)
add_subdirectory(idl)
add_subdirectory(drivers)
add_subdirectory(daemon)
# Shipped data and units: installed only (README.md, "Install").
add_subdirectory(config)
add_subdirectory(systemd)
if(SOFTGRASP_BUILD_TESTS)
  add_subdirectory(tests)
endif()

softgrasp_check_layers()
softgrasp_prune_build()
include(SoftgraspPackaging)
