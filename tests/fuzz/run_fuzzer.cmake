# ctest fuzz_<harness>: runs one fuzzer for a bounded time over its corpus.
#   cmake -DHARNESS=ply -DFUZZER=<fuzz tree>/tests/fuzz/ply_fuzzer -DWORK_DIR=<build>/fuzz-runs/ply
#         -DSEEDS=tests/fuzz/seeds/ply -DSHIPPED="a.ply|b.ply" -DREGRESSIONS=tests/fuzz/regressions/ply
#         -P run_fuzzer.cmake
# $SOFTGRASP_FUZZ_SECONDS: seconds of fuzzing (default 20). The corpus grows
# in WORK_DIR/corpus from run to run (seeded from SEEDS, SHIPPED and
# REGRESSIONS); a crash, leak, timeout (10 s per input) or out-of-memory
# (2 GB) fails the test and leaves the input in WORK_DIR/artifacts: keep it
# in tests/fuzz/regressions/<harness>/ once fixed.
cmake_minimum_required(VERSION 3.25)  # script mode: the policies of the project (IN_LIST)
set(seconds 20)
if(DEFINED ENV{SOFTGRASP_FUZZ_SECONDS})
  set(seconds $ENV{SOFTGRASP_FUZZ_SECONDS})
endif()
set(corpus ${WORK_DIR}/corpus)
set(seed_dir ${WORK_DIR}/seeds)
set(artifacts ${WORK_DIR}/artifacts)
file(MAKE_DIRECTORY ${corpus} ${seed_dir} ${artifacts})

# Seeds, refreshed every run: the hand-made ones and the shipped files. The
# Gmsh harnesses take a file without its $MeshFormat section.
file(GLOB old ${seed_dir}/*)
if(old)
  file(REMOVE ${old})
endif()
file(GLOB hand_made ${SEEDS}/*)
string(REPLACE "|" ";" shipped_globs "${SHIPPED}")
set(shipped "")
foreach(g IN LISTS shipped_globs)
  file(GLOB found ${g})
  list(APPEND shipped ${found})
endforeach()
foreach(f IN LISTS hand_made shipped)
  get_filename_component(name ${f} NAME)
  if(HARNESS MATCHES "^gmsh" AND f IN_LIST shipped)
    file(READ ${f} text)
    string(FIND "${text}" "$EndMeshFormat\n" at)
    if(at GREATER_EQUAL 0)
      math(EXPR at "${at} + 15")
      string(SUBSTRING "${text}" ${at} -1 text)
    endif()
    file(WRITE ${seed_dir}/shipped-${name} "${text}")
  elseif(f IN_LIST shipped)
    file(COPY_FILE ${f} ${seed_dir}/shipped-${name})
  else()
    file(COPY_FILE ${f} ${seed_dir}/${name})
  endif()
endforeach()

set(dirs ${corpus} ${seed_dir})
if(EXISTS ${REGRESSIONS})
  list(APPEND dirs ${REGRESSIONS})
endif()
execute_process(
  COMMAND ${FUZZER} -max_total_time=${seconds} -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048
          -print_final_stats=1 -artifact_prefix=${artifacts}/ ${dirs}
  WORKING_DIRECTORY ${WORK_DIR}
  RESULT_VARIABLE rc
  OUTPUT_VARIABLE out
  ERROR_VARIABLE err)
file(WRITE ${WORK_DIR}/last-run.log "${out}${err}")

string(REGEX MATCH "stat::number_of_executed_units: ([0-9]+)" _ "${err}")
set(execs "${CMAKE_MATCH_1}")
file(GLOB corpus_files ${corpus}/*)
list(LENGTH corpus_files corpus_size)
if(NOT rc EQUAL 0)
  string(REGEX MATCH "SUMMARY: [^\n]*" summary "${err}")
  string(REGEX MATCH "Test unit written to [^\n]*" unit "${err}")
  message(FATAL_ERROR
    "fuzz_${HARNESS}: a finding after ${execs} executions: ${summary}\n${unit}\n"
    "log: ${WORK_DIR}/last-run.log; fix it, then keep the input in tests/fuzz/regressions/${HARNESS}/")
endif()
message(STATUS "fuzz_${HARNESS}: ${seconds} s, ${execs} executions, corpus ${corpus_size} inputs, no finding")
