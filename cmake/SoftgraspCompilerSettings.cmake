# Warnings as errors on softgrasp's own targets; third-party headers are
# included as SYSTEM so their warnings never fail the build.
add_library(softgrasp_warnings INTERFACE)
target_compile_options(softgrasp_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Werror
  -Wshadow -Wnon-virtual-dtor -Woverloaded-virtual -Wcast-align
  -Wmissing-declarations -Wimplicit-fallthrough)

find_program(SOFTGRASP_CCACHE ccache)
if(SOFTGRASP_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER "${SOFTGRASP_CCACHE}")
  set(CMAKE_CXX_COMPILER_LAUNCHER "${SOFTGRASP_CCACHE}")
endif()

set(SOFTGRASP_SANITIZE "" CACHE STRING "Sanitizers to enable, e.g. address,undefined")
if(SOFTGRASP_SANITIZE)
  add_compile_options(-fsanitize=${SOFTGRASP_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${SOFTGRASP_SANITIZE})
endif()

# softgrasp_add_tests(NAME name LABELS l1 [l2 ...] SOURCES ... LIBS ...)
# One test executable per library; each TEST() becomes its own ctest entry.
function(softgrasp_add_tests)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "LABELS;SOURCES;LIBS" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 600)
  endif()
  if(NOT T_SOURCES)
    return()
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} softgrasp_test_support GTest::gmock_main softgrasp_warnings)
  # Tests find shipped data (scenes, meshes) relative to the source tree.
  target_include_directories(${T_NAME} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)
  target_compile_definitions(${T_NAME} PRIVATE SOFTGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${T_NAME}
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
    PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT}
    DISCOVERY_TIMEOUT 60)
endfunction()
