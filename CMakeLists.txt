cmake_minimum_required(VERSION 3.25)
project(softgrasp VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
option(SOFTGRASP_BUILD_TESTS "Build the unit and integration tests" ON)
option(SOFTGRASP_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

include(SoftgraspCompilerSettings)
include(SoftgraspDependencies)

if(SOFTGRASP_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
  add_subdirectory(tests/support)
endif()

# Dependency order (ARCHITECTURE.md): a library never reaches up this list.
add_subdirectory(libqp)
add_subdirectory(libfem)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/idl/CMakeLists.txt)
  add_subdirectory(idl)
endif()
add_subdirectory(drivers)
add_subdirectory(daemon)
if(SOFTGRASP_BUILD_TESTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/e2e/CMakeLists.txt)
  add_subdirectory(tests/e2e)
endif()
