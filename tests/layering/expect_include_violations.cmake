# cmake/check_layering.cmake must pass a clean tree and fail, naming the file
# and the header, on a library that includes a header it may not use and on
# a library folder that has no layer. Scratch trees under WORK_DIR.
#   cmake -DSOURCE_DIR=<softgrasp> -DWORK_DIR=<dir> -P expect_include_violations.cmake
cmake_minimum_required(VERSION 3.25)
set(checker "${SOURCE_DIR}/cmake/check_layering.cmake")

# check(<name> <expect: pass|fail> <regex the output must match> <path=content>...)
function(check name expect pattern)
  set(tree "${WORK_DIR}/${name}")
  file(REMOVE_RECURSE "${tree}")
  foreach(entry IN LISTS ARGN)
    string(FIND "${entry}" "=" eq)
    string(SUBSTRING "${entry}" 0 ${eq} path)
    math(EXPR from "${eq} + 1")
    string(SUBSTRING "${entry}" ${from} -1 content)
    file(WRITE "${tree}/${path}" "${content}\n")
  endforeach()
  execute_process(COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${tree} -P ${checker}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(out "${out}${err}")
  if(expect STREQUAL "pass" AND NOT rc EQUAL 0)
    message(FATAL_ERROR "${name}: check_layering failed on a clean tree:\n${out}")
  elseif(expect STREQUAL "fail" AND rc EQUAL 0)
    message(FATAL_ERROR "${name}: check_layering passed a tree that breaks the layers:\n${out}")
  endif()
  if(NOT out MATCHES "${pattern}")
    message(FATAL_ERROR "${name}: output does not match '${pattern}':\n${out}")
  endif()
  message(STATUS "${name}: ${expect}ed as expected")
endfunction()

# Allowed: own headers, a lower library, a test including anything.
check(clean pass "2 files of library code"
  "libqp/include/softgrasp/qp/a.hpp=#include \"softgrasp/core/error.hpp\""
  "libqp/src/a.cpp=#include \"softgrasp/qp/a.hpp\""
  "libqp/test/a_test.cpp=#include \"softgrasp/planner/grasp_selection.hpp\"")
# qp may use core only: a source and a public header reaching up.
check(reaches_up fail
  "libqp/src/b.cpp \\(qp\\) includes softgrasp/planner/grasp_selection.hpp, but qp may use only: core"
  "libqp/src/b.cpp=#include <softgrasp/planner/grasp_selection.hpp>"
  "libqp/include/softgrasp/qp/ok.hpp=#include \"softgrasp/core/error.hpp\"")
check(header_reaches_up fail
  "daemon/loop/include/softgrasp/loop/x.hpp \\(loop\\) includes softgrasp/dds/bridge.hpp"
  "daemon/loop/include/softgrasp/loop/x.hpp=  #  include \"softgrasp/dds/bridge.hpp\"")
# Test support is not a library: library code may not include it.
check(test_support fail "libfem/src/c.cpp \\(fem\\) includes softgrasp/test_support/alloc_counter.hpp"
  "libfem/src/c.cpp=#include \"softgrasp/test_support/alloc_counter.hpp\"")
# A new library folder must be given a layer.
check(unmapped fail "libnew/: a library folder with no layer"
  "libnew/src/d.cpp=#include \"softgrasp/core/error.hpp\"")
