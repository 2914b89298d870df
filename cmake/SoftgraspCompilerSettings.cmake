# Warnings as errors on softgrasp's own targets; third-party headers are
# included as SYSTEM so their warnings never fail the build.
add_library(softgrasp_warnings INTERFACE)
target_compile_options(softgrasp_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Werror
  -Wshadow -Wnon-virtual-dtor -Woverloaded-virtual -Wcast-align
  -Wmissing-declarations -Wimplicit-fallthrough)

find_program(SOFTGRASP_CCACHE ccache)
if(SOFTGRASP_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  # CCACHE_BASEDIR makes paths under the source tree relative in ccache's
  # hash, and CCACHE_NOHASHDIR keeps the working directory out of it (it is
  # hashed by default with -g), so build trees and clones side by side share
  # cached objects instead of each compiling everything once. The price: a
  # cached object's debug info may name another tree's directory.
  set(_softgrasp_launcher ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} CCACHE_NOHASHDIR=1
                          ${SOFTGRASP_CCACHE})
  set(CMAKE_C_COMPILER_LAUNCHER ${_softgrasp_launcher})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${_softgrasp_launcher})
else()
  # __FILE__ and std::source_location (SOFTGRASP_INVARIANT's message)
  # relative to the source tree, so an installed binary names no checkout.
  # Under ccache, CCACHE_BASEDIR already hands the compiler relative paths.
  add_compile_options(-fmacro-prefix-map=${PROJECT_SOURCE_DIR}/=)
endif()

set(SOFTGRASP_SANITIZE "" CACHE STRING "Sanitizers to enable, e.g. address,undefined")
if(SOFTGRASP_SANITIZE)
  add_compile_options(-fsanitize=${SOFTGRASP_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${SOFTGRASP_SANITIZE})
endif()

# Every test runs with DDS on loopback only (config/dds/loopback.xml: lo,
# no multicast, unicast peers 127.0.0.1), whatever the developer's shell
# has. softgrasp_add_tests sets it; a plain add_test should set
#   set_tests_properties(t PROPERTIES ENVIRONMENT "${SOFTGRASP_TEST_ENVIRONMENT}")
set(SOFTGRASP_TEST_ENVIRONMENT "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/config/dds/loopback.xml")

# softgrasp_add_tests(NAME name LABELS l1 [l2 ...] SOURCES ... LIBS ...
#                     [TIMEOUT seconds] [RUN_SERIAL])
# One test executable; each TEST() becomes its own ctest entry carrying every
# label given. RUN_SERIAL for timing-sensitive or machine-filling tests.
function(softgrasp_add_tests)
  cmake_parse_arguments(T "RUN_SERIAL" "NAME;TIMEOUT" "LABELS;SOURCES;LIBS" ${ARGN})
  if(NOT T_SOURCES)
    return()
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 600)
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} softgrasp_test_support GTest::gmock_main softgrasp_warnings)
  # Tests find shipped data (scenes, meshes) relative to the source tree.
  target_include_directories(${T_NAME} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)
  target_compile_definitions(${T_NAME} PRIVATE SOFTGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set(serial "")
  if(T_RUN_SERIAL)
    set(serial RUN_SERIAL TRUE)
  endif()
  gtest_discover_tests(${T_NAME}
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
    PROPERTIES TIMEOUT ${T_TIMEOUT} ${serial} ENVIRONMENT "${SOFTGRASP_TEST_ENVIRONMENT}"
    DISCOVERY_TIMEOUT 60)
  # gtest_discover_tests (CMake 3.25) flattens a list-valued property, so
  # "LABELS a;b" would arrive as LABELS=a plus a property named b. Label the
  # discovered tests from an include file that ctest reads after them.
  string(JOIN ";" labels ${T_LABELS})
  set(relabel "${CMAKE_CURRENT_BINARY_DIR}/${T_NAME}_labels.cmake")
  file(WRITE ${relabel}
    "foreach(t IN LISTS ${T_NAME}_TESTS)\n"
    "  set_tests_properties(\"\${t}\" PROPERTIES LABELS \"${labels}\")\n"
    "endforeach()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${relabel})
endfunction()
