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
  # CCACHE_SLOPPINESS lets ccache cache the precompiled header of the tests
  # and the objects that use it (ccache's manual, "Precompiled headers"):
  # a .gch records the macros and __DATE__/__TIME__ state ccache cannot hash.
  set(_softgrasp_launcher ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} CCACHE_NOHASHDIR=1
                          CCACHE_SLOPPINESS=pch_defines,time_macros ${SOFTGRASP_CCACHE})
  set(CMAKE_C_COMPILER_LAUNCHER ${_softgrasp_launcher})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${_softgrasp_launcher})
  set(SOFTGRASP_CCACHE_LAUNCHER ON)
else()
  # __FILE__ and std::source_location (SOFTGRASP_INVARIANT's message)
  # relative to the source tree, so an installed binary names no checkout.
  # Under ccache, CCACHE_BASEDIR already hands the compiler relative paths.
  add_compile_options(-fmacro-prefix-map=${PROJECT_SOURCE_DIR}/=)
  set(SOFTGRASP_CCACHE_LAUNCHER OFF)
endif()

# --- Sanitizers (presets asan, tsan; docs/design.md, "Build") ---------------
set(SOFTGRASP_SANITIZE "" CACHE STRING "Sanitizers to enable: address,undefined or thread")
set(SOFTGRASP_SANITIZER_REPORTS "${PROJECT_BINARY_DIR}/sanitizer-reports")
set(SOFTGRASP_SANITIZER_ENVIRONMENT "")
if(SOFTGRASP_SANITIZE)
  add_compile_options(-fsanitize=${SOFTGRASP_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  # GCC's manual warns that the sanitizers raise the rate of false
  # -Wmaybe-uninitialized warnings (GCC 12 gives them inside libstdc++'s
  # <regex> at -O1). The release build keeps the warning as an error.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
  add_link_options(-fsanitize=${SOFTGRASP_SANITIZE})
  # Every report, of a test or of a program it spawns (softgraspd, the CLI,
  # the peers: a child's exit code is not always checked, e.g. after a
  # kill), is written to SOFTGRASP_SANITIZER_REPORTS/<tool>.<pid>;
  # scripts/test.sh fails a pass that leaves any report there and prints it.
  set(_reports "${SOFTGRASP_SANITIZER_REPORTS}")
  if(SOFTGRASP_SANITIZE MATCHES "address")
    # detect_leaks: LeakSanitizer at exit. Stack use-after-return
    # detection stays off (its fake stacks cost ~2x memory and time).
    list(APPEND SOFTGRASP_SANITIZER_ENVIRONMENT
         "ASAN_OPTIONS=detect_leaks=1:check_initialization_order=1:strict_init_order=1:log_path=${_reports}/asan")
  endif()
  if(SOFTGRASP_SANITIZE MATCHES "undefined")
    list(APPEND SOFTGRASP_SANITIZER_ENVIRONMENT
         "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:log_path=${_reports}/ubsan")
  endif()
  if(SOFTGRASP_SANITIZE MATCHES "thread")
    # cmake/tsan-suppressions.txt says what is suppressed and why (only
    # Cyclone DDS's own internals).
    list(APPEND SOFTGRASP_SANITIZER_ENVIRONMENT
         "TSAN_OPTIONS=second_deadlock_stack=1:suppressions=${PROJECT_SOURCE_DIR}/cmake/tsan-suppressions.txt:log_path=${_reports}/tsan")
  endif()
endif()

# Slow-under-sanitizer tests get more time (a scaled TIMEOUT), never a
# weaker check: the sanitizer presets set this factor.
set(SOFTGRASP_TEST_TIMEOUT_FACTOR 1 CACHE STRING "Factor on every softgrasp_add_tests TIMEOUT")

# Every test runs with DDS on loopback only (config/dds/loopback.xml: lo,
# no multicast, unicast peers 127.0.0.1), whatever the developer's shell
# has, and with the sanitizer options above. softgrasp_add_tests sets it; a
# plain add_test should set
#   set_tests_properties(t PROPERTIES ENVIRONMENT "${SOFTGRASP_TEST_ENVIRONMENT}")
set(SOFTGRASP_TEST_ENVIRONMENT "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/config/dds/loopback.xml"
                               ${SOFTGRASP_SANITIZER_ENVIRONMENT})

# --- Which tests are built ---------------------------------------------------
# The tsan preset builds only the test executables carrying one of these
# labels, and of the rest of the tree only what they need (programs they
# spawn included): softgrasp_prune_build() takes everything else out of the
# default build target.
set(SOFTGRASP_TEST_LABELS "" CACHE STRING
    "Build only the test executables with one of these labels (;-list); empty: all")

# Precompiled headers for the test executables: GoogleTest/GMock and Eigen
# are most of a test file's compile time. One PCH (target softgrasp_test_pch,
# tests/support) is shared by every test executable through REUSE_FROM,
# so it has exactly their flags and definitions.
option(SOFTGRASP_TEST_PCH "Precompile GoogleTest, GMock and Eigen for the test executables" ON)

# The flags the shared test PCH must have in common with its users, and the
# -fpch-preprocess ccache needs to see the PCH when it preprocesses.
function(_softgrasp_test_flags target)
  target_compile_definitions(${target} PRIVATE SOFTGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(SOFTGRASP_TEST_PCH AND SOFTGRASP_CCACHE_LAUNCHER)
    target_compile_options(${target} PRIVATE -fpch-preprocess)
  endif()
endfunction()

# softgrasp_add_tests(NAME name LABELS l1 [l2 ...] SOURCES ... LIBS ...
#                     [TIMEOUT seconds] [RUN_SERIAL])
# One test executable; each TEST() becomes its own ctest entry carrying every
# label given. RUN_SERIAL for timing-sensitive or machine-filling tests.
# With SOFTGRASP_TEST_LABELS set and none of them among LABELS, the target
# is still defined (callers may add definitions to it) but not built and
# not registered with ctest.
# softgrasp_labels_selected(<out> label...): TRUE if SOFTGRASP_TEST_LABELS
# is empty (every test) or names one of the labels.
function(softgrasp_labels_selected out)
  set(selected TRUE)
  if(SOFTGRASP_TEST_LABELS)
    set(selected FALSE)
    foreach(l IN LISTS ARGN)
      if(l IN_LIST SOFTGRASP_TEST_LABELS)
        set(selected TRUE)
      endif()
    endforeach()
  endif()
  set(${out} ${selected} PARENT_SCOPE)
endfunction()

function(softgrasp_add_tests)
  cmake_parse_arguments(T "RUN_SERIAL" "NAME;TIMEOUT" "LABELS;SOURCES;LIBS" ${ARGN})
  if(NOT T_SOURCES)
    return()
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 600)
  endif()
  math(EXPR T_TIMEOUT "${T_TIMEOUT} * ${SOFTGRASP_TEST_TIMEOUT_FACTOR}")
  softgrasp_labels_selected(selected ${T_LABELS})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} softgrasp_test_support GTest::gmock_main softgrasp_warnings)
  # Tests find shipped data (scenes, meshes) relative to the source tree.
  target_include_directories(${T_NAME} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)
  _softgrasp_test_flags(${T_NAME})
  if(SOFTGRASP_TEST_PCH)
    target_precompile_headers(${T_NAME} REUSE_FROM softgrasp_test_pch)
  endif()
  if(NOT selected)
    set_target_properties(${T_NAME} PROPERTIES EXCLUDE_FROM_ALL TRUE)
    return()
  endif()
  set_property(GLOBAL APPEND PROPERTY SOFTGRASP_SELECTED_TESTS ${T_NAME})
  set(serial "")
  if(T_RUN_SERIAL)
    set(serial RUN_SERIAL TRUE)
  endif()
  gtest_discover_tests(${T_NAME}
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
    PROPERTIES TIMEOUT ${T_TIMEOUT} ${serial}
    DISCOVERY_TIMEOUT 60)
  # gtest_discover_tests (CMake 3.25) flattens a list-valued property, so
  # "LABELS a;b" would arrive as LABELS=a plus a property named b (and so
  # would a list of ENVIRONMENT entries). Label the discovered tests and set
  # their environment from an include file that ctest reads after them.
  string(JOIN ";" labels ${T_LABELS})
  string(JOIN ";" environment ${SOFTGRASP_TEST_ENVIRONMENT})
  set(relabel "${CMAKE_CURRENT_BINARY_DIR}/${T_NAME}_labels.cmake")
  file(WRITE ${relabel}
    "foreach(t IN LISTS ${T_NAME}_TESTS)\n"
    "  set_tests_properties(\"\${t}\" PROPERTIES LABELS \"${labels}\" ENVIRONMENT \"${environment}\")\n"
    "endforeach()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${relabel})
endfunction()

# With SOFTGRASP_TEST_LABELS set: every library and program leaves the
# default build target, so `cmake --build` makes the selected test
# executables and what they link or depend on (add_dependencies on the
# programs they spawn), nothing else. Called once, after every folder.
function(softgrasp_prune_build)
  if(NOT SOFTGRASP_TEST_LABELS)
    return()
  endif()
  get_property(selected GLOBAL PROPERTY SOFTGRASP_SELECTED_TESTS)
  set(dirs "${PROJECT_SOURCE_DIR}")
  while(dirs)
    list(POP_FRONT dirs dir)
    get_property(subdirs DIRECTORY "${dir}" PROPERTY SUBDIRECTORIES)
    list(APPEND dirs ${subdirs})
    get_property(targets DIRECTORY "${dir}" PROPERTY BUILDSYSTEM_TARGETS)
    foreach(t IN LISTS targets)
      get_target_property(type ${t} TYPE)
      if(type MATCHES "^(EXECUTABLE|STATIC_LIBRARY|SHARED_LIBRARY|MODULE_LIBRARY|OBJECT_LIBRARY)$"
         AND NOT t IN_LIST selected)
        set_target_properties(${t} PROPERTIES EXCLUDE_FROM_ALL TRUE)
      endif()
    endforeach()
  endwhile()
  list(JOIN selected " " text)
  message(STATUS "softgrasp: SOFTGRASP_TEST_LABELS=${SOFTGRASP_TEST_LABELS}: building ${text} and their dependencies")
endfunction()
