# softgrasp_check_layers() (cmake/SoftgraspLibraries.cmake) must let a
# project configure whose libraries follow SOFTGRASP_LAYERS, and fail the
# configure step, naming the target and the link, when a lower library links
# a higher one. The probe project (probe/) declares qp and planner; planner
# may use qp, qp may use only core.
#   cmake -DSOURCE_DIR=<softgrasp> -DWORK_DIR=<dir> -DGENERATOR=<g> -DCXX_COMPILER=<c> -P expect_configure_failure.cmake
cmake_minimum_required(VERSION 3.25)
set(probe "${CMAKE_CURRENT_LIST_DIR}/probe")

function(configure name reach_up)
  file(REMOVE_RECURSE "${WORK_DIR}/${name}")
  execute_process(
    COMMAND ${CMAKE_COMMAND} -S ${probe} -B ${WORK_DIR}/${name} -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
            -DSOFTGRASP_SOURCE_DIR=${SOURCE_DIR} -DPROBE_REACH_UP=${reach_up}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(rc ${rc} PARENT_SCOPE)
  set(out "${out}${err}" PARENT_SCOPE)
endfunction()

configure(follows_layers OFF)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "a project that follows the layers failed to configure:\n${out}")
endif()

configure(reaches_up ON)
if(rc EQUAL 0)
  message(FATAL_ERROR "a project whose qp links planner configured without error:\n${out}")
endif()
set(expected "softgrasp: a library reaches up the dependency graph.*"
             "softgrasp_qp \\(qp\\) links softgrasp::planner, but qp may use only: core")
string(JOIN "" expected ${expected})
if(NOT out MATCHES "${expected}")
  message(FATAL_ERROR "configure failed, but not with the layer check's message:\n${out}")
endif()
message(STATUS "the layer check fails the configure step when a library reaches up")
