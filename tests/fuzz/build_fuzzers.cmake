# ctest fuzz_build: configures (once) and builds the fuzz tree, clang with
# libFuzzer + ASan + UBSan, at -O1 with assertions (Eigen's, libstdc++'s).
#   cmake -DSOURCE_DIR=... -DBINARY_DIR=... -DCXX=clang++-16 -DCC=clang-16 -DGENERATOR=Ninja -P build_fuzzers.cmake
# $SOFTGRASP_FUZZ_JOBS: build jobs (default 2).
cmake_minimum_required(VERSION 3.25)  # script mode: the policies of the project (IN_LIST)
string(TIMESTAMP start "%s")
set(jobs 2)
if(DEFINED ENV{SOFTGRASP_FUZZ_JOBS})
  set(jobs $ENV{SOFTGRASP_FUZZ_JOBS})
endif()
if(NOT EXISTS ${BINARY_DIR}/CMakeCache.txt)
  execute_process(
    COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${BINARY_DIR} -G ${GENERATOR}
            -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_C_COMPILER=${CC} -DCMAKE_BUILD_TYPE=Debug
            "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g" "-DCMAKE_C_FLAGS_DEBUG=-O1 -g"
            -DSOFTGRASP_FUZZ_BUILD=ON -DSOFTGRASP_BUILD_TESTS=OFF -DSOFTGRASP_BUILD_BENCHMARKS=OFF
    RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    file(REMOVE ${BINARY_DIR}/CMakeCache.txt)
    message(FATAL_ERROR "fuzz_build: configuring the fuzz tree in ${BINARY_DIR} failed")
  endif()
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BINARY_DIR} -j ${jobs} RESULT_VARIABLE rc)
string(TIMESTAMP end "%s")
math(EXPR seconds "${end} - ${start}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "fuzz_build: building the fuzzers failed (${seconds} s)")
endif()
message(STATUS "fuzz_build: fuzzers built in ${BINARY_DIR}/tests/fuzz in ${seconds} s")
