# tests/fuzz: a libFuzzer harness per parser (docs/reliability.md, "Fuzzing").
#
#  - In the fuzz tree (SOFTGRASP_FUZZ_BUILD, clang): <harness>_fuzzer, the
#    harness linked with libFuzzer, ASan and UBSan.
#  - In every other build: fuzz_replay_<harness>, the same harness source with
#    replay_main.cpp, and a ctest (label fuzz_replay) that feeds it the kept
#    regression inputs and the hand-made seeds; and, where clang++-16 is
#    installed, the fuzz pass (label fuzz): fuzz_build configures and builds
#    the fuzz tree in <build>/fuzz, then fuzz_<harness> runs each fuzzer for
#    $SOFTGRASP_FUZZ_SECONDS (default 20) seconds.

# <harness> <libraries>: what each harness links.
set(_fuzz_harnesses gmsh22 gmsh41 tetgen scene cell keypoints ply pcd xyz dds)
set(_fuzz_libs_gmsh22 softgrasp::fem)
set(_fuzz_libs_gmsh41 softgrasp::fem)
set(_fuzz_libs_tetgen softgrasp::fem)
set(_fuzz_libs_scene softgrasp::fem fmt::fmt)
set(_fuzz_libs_cell softgrasp::config)
set(_fuzz_libs_keypoints softgrasp::cloud)
set(_fuzz_libs_ply softgrasp::cloud)
set(_fuzz_libs_pcd softgrasp::cloud)
set(_fuzz_libs_xyz softgrasp::cloud)
set(_fuzz_libs_dds softgrasp::dds)

# Seeds beyond tests/fuzz/seeds/<harness>/: shipped files (globs, relative to
# the source tree). The Gmsh harnesses supply the $MeshFormat section
# themselves: it is cut from their seeds (run_fuzzer.cmake).
set(_fuzz_shipped_gmsh22 libfem/test/data/sphere_msh22.msh)
set(_fuzz_shipped_gmsh41 config/scenes/liver.msh config/scenes/liver_coarse.msh config/scenes/tissue.msh
    config/scenes/beam.msh config/scenes/beam_coarse.msh libfem/test/data/sphere_msh41.msh
    libfem/test/data/sphere_nophys_msh41.msh)
set(_fuzz_shipped_scene config/scenes/*.yaml)
set(_fuzz_shipped_cell config/cells/*.yaml)
set(_fuzz_shipped_keypoints config/targets/*.csv)
set(_fuzz_shipped_ply config/targets/*.ply)

add_library(softgrasp_fuzz_support STATIC fuzz_support.cpp)
target_link_libraries(softgrasp_fuzz_support PUBLIC softgrasp::core PRIVATE softgrasp_warnings)

function(_softgrasp_fuzz_target target harness)
  add_executable(${target} harness/${harness}_fuzzer.cpp ${ARGN})
  target_link_libraries(${target} PRIVATE softgrasp_fuzz_support ${_fuzz_libs_${harness}} softgrasp_warnings)
  target_compile_definitions(${target} PRIVATE SOFTGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

if(SOFTGRASP_FUZZ_BUILD)
  foreach(h IN LISTS _fuzz_harnesses)
    _softgrasp_fuzz_target(${h}_fuzzer ${h})
    target_link_options(${h}_fuzzer PRIVATE -fsanitize=fuzzer)
  endforeach()
  return()
endif()

foreach(h IN LISTS _fuzz_harnesses)
  _softgrasp_fuzz_target(fuzz_replay_${h} ${h} replay_main.cpp)
  add_test(NAME fuzz_replay_${h}
           COMMAND fuzz_replay_${h} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${h} ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${h})
  set_tests_properties(fuzz_replay_${h} PROPERTIES LABELS fuzz_replay TIMEOUT 300)
endforeach()

# clang 16: the oldest Debian clang that compiles libstdc++ 12's <expected>
# and <source_location> (CMakeLists.txt, SOFTGRASP_FUZZ_BUILD).
find_program(SOFTGRASP_FUZZ_CXX clang++-16)
find_program(SOFTGRASP_FUZZ_CC clang-16)
option(SOFTGRASP_FUZZ_TESTS "Add the fuzz pass (ctest label fuzz; needs clang-16 and libclang-rt-16-dev)" ON)
if(NOT SOFTGRASP_FUZZ_TESTS)
  return()
endif()
if(NOT SOFTGRASP_FUZZ_CXX OR NOT SOFTGRASP_FUZZ_CC)
  message(STATUS "softgrasp: no clang++-16/clang-16: the fuzz pass (ctest -L fuzz) is not added")
  return()
endif()

set(_fuzz_tree ${CMAKE_BINARY_DIR}/fuzz)
add_test(NAME fuzz_build
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${_fuzz_tree}
                 -DCXX=${SOFTGRASP_FUZZ_CXX} -DCC=${SOFTGRASP_FUZZ_CC} -DGENERATOR=${CMAKE_GENERATOR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/build_fuzzers.cmake)
set_tests_properties(fuzz_build PROPERTIES LABELS fuzz TIMEOUT 1800 FIXTURES_SETUP softgrasp_fuzz_tree)
foreach(h IN LISTS _fuzz_harnesses)
  set(shipped "")
  foreach(g IN LISTS _fuzz_shipped_${h})
    list(APPEND shipped ${PROJECT_SOURCE_DIR}/${g})
  endforeach()
  string(REPLACE ";" "|" shipped "${shipped}")
  add_test(NAME fuzz_${h}
           COMMAND ${CMAKE_COMMAND} -DHARNESS=${h} -DFUZZER=${_fuzz_tree}/tests/fuzz/${h}_fuzzer
                   -DWORK_DIR=${CMAKE_BINARY_DIR}/fuzz-runs/${h} -DSEEDS=${CMAKE_CURRENT_SOURCE_DIR}/seeds/${h}
                   -DSHIPPED=${shipped} -DREGRESSIONS=${CMAKE_CURRENT_SOURCE_DIR}/regressions/${h}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake)
  # The bounded run plus libFuzzer's start-up and the corpus load.
  set_tests_properties(fuzz_${h} PROPERTIES LABELS fuzz TIMEOUT 3600 FIXTURES_REQUIRED softgrasp_fuzz_tree)
endforeach()
