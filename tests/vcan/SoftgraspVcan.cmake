# softgrasp_add_vcan_test(NAME name SCRIPT guest.sh
#                         [PROGRAMS target ...] [FILES src=/dest ...]
#                         [CHECK host-command] [TIMEOUT seconds] [LABELS extra ...])
# A ctest that boots the vcan guest (scripts/vcan-guest.sh, docs/vcan.md):
# SCRIPT runs in it with vcan0 up and the PROGRAMS (targets of this build,
# with their shared libraries) on PATH; the test's status is SCRIPT's, then
# CHECK's, run on the host with the folder holding what SCRIPT left in
# $VCAN_OUT. Labelled vcan (and LABELS), RUN_SERIAL (a TCG guest fills a
# core), TIMEOUT scaled like softgrasp_add_tests'. The guest's own hard
# limit is 20 s below TIMEOUT, so a hung guest is reported with its console
# before ctest kills the test. Usable from any folder:
#   include(${PROJECT_SOURCE_DIR}/tests/vcan/SoftgraspVcan.cmake)
include_guard(GLOBAL)

set(SOFTGRASP_VCAN_GUEST "${CMAKE_CURRENT_LIST_DIR}/../../scripts/vcan-guest.sh")
# One cache of the base initramfs per build tree, shared by every vcan test.
set(SOFTGRASP_VCAN_WORK "${PROJECT_BINARY_DIR}/vcan-guest")
cmake_path(NORMAL_PATH SOFTGRASP_VCAN_GUEST)

function(softgrasp_add_vcan_test)
  cmake_parse_arguments(V "" "NAME;SCRIPT;CHECK;TIMEOUT" "PROGRAMS;FILES;LABELS" ${ARGN})
  if(NOT V_NAME OR NOT V_SCRIPT)
    message(FATAL_ERROR "softgrasp_add_vcan_test: NAME and SCRIPT are required")
  endif()
  set(labels vcan ${V_LABELS})
  softgrasp_labels_selected(selected ${labels})
  if(NOT selected)
    return()
  endif()
  if(NOT V_TIMEOUT)
    set(V_TIMEOUT 180)
  endif()
  math(EXPR V_TIMEOUT "${V_TIMEOUT} * ${SOFTGRASP_TEST_TIMEOUT_FACTOR}")
  math(EXPR guest_timeout "${V_TIMEOUT} - 20")

  cmake_path(ABSOLUTE_PATH V_SCRIPT BASE_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set(args --work ${SOFTGRASP_VCAN_WORK} --name ${V_NAME} --script ${V_SCRIPT} --timeout ${guest_timeout})
  foreach(p IN LISTS V_PROGRAMS)
    list(APPEND args --program $<TARGET_FILE:${p}>)
    # The program is built by the default target even when
    # SOFTGRASP_TEST_LABELS prunes the build (softgrasp_prune_build).
    set_property(GLOBAL APPEND PROPERTY SOFTGRASP_SELECTED_TESTS ${p})
  endforeach()
  foreach(f IN LISTS V_FILES)
    list(APPEND args --file ${f})
  endforeach()
  if(V_CHECK)
    cmake_path(ABSOLUTE_PATH V_CHECK BASE_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
    list(APPEND args --check ${V_CHECK})
  endif()
  add_test(NAME ${V_NAME} COMMAND ${SOFTGRASP_VCAN_GUEST} ${args})
  set_tests_properties(${V_NAME} PROPERTIES LABELS "${labels}" RUN_SERIAL TRUE TIMEOUT ${V_TIMEOUT})
endfunction()
