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
include(SoftgraspLibraries)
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
