# Test-only helpers shared by every test executable (softgrasp/test_support/).
add_library(softgrasp_test_support STATIC alloc_counter.cpp)
target_include_directories(softgrasp_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(softgrasp_test_support PRIVATE softgrasp_warnings)

# The precompiled header every softgrasp_add_tests executable reuses
# (SOFTGRASP_TEST_PCH, cmake/SoftgraspCompilerSettings.cmake): GoogleTest,
# GMock, Eigen's dense modules and the standard headers the tests use most.
# A PCH is reused only by targets with the same compile flags, so this
# target gets the test executables' flags (_softgrasp_test_flags) and links
# what every test links; macros a test adds (-DIPC_TEST_PEER=...) are not
# seen by these headers, which is what GCC requires to reuse it.
if(SOFTGRASP_TEST_PCH)
  add_library(softgrasp_test_pch OBJECT test_pch.cpp)
  target_link_libraries(softgrasp_test_pch PRIVATE GTest::gmock Eigen3::Eigen softgrasp_warnings)
  _softgrasp_test_flags(softgrasp_test_pch)
  target_precompile_headers(softgrasp_test_pch PRIVATE
    <gtest/gtest.h> <gmock/gmock.h>
    <Eigen/Dense>
    <algorithm> <array> <chrono> <cmath> <cstdint> <cstdio> <cstdlib> <cstring> <filesystem> <fstream>
    <functional> <limits> <map> <memory> <optional> <set> <sstream> <string> <string_view> <thread>
    <utility> <vector>)
endif()
