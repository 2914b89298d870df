# A two-library project for tests/layering/expect_configure_failure.cmake:
# planner may use qp; with PROBE_REACH_UP, qp links planner, which its row
# forbids, and softgrasp_check_layers() must stop the configure step.
cmake_minimum_required(VERSION 3.25)
project(softgrasp_layering_probe LANGUAGES CXX)
option(PROBE_REACH_UP "qp links planner" OFF)
include(${SOFTGRASP_SOURCE_DIR}/cmake/SoftgraspLibraries.cmake)
add_library(softgrasp_warnings INTERFACE)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/empty.cpp "")

softgrasp_add_library(planner SOURCES ${CMAKE_CURRENT_BINARY_DIR}/empty.cpp PUBLIC softgrasp::qp)
if(PROBE_REACH_UP)
  softgrasp_add_library(qp SOURCES ${CMAKE_CURRENT_BINARY_DIR}/empty.cpp PRIVATE softgrasp::planner)
else()
  softgrasp_add_library(qp SOURCES ${CMAKE_CURRENT_BINARY_DIR}/empty.cpp)
endif()
softgrasp_check_layers()
