# libfem: tetrahedral meshes, materials, assembly, CHOLMOD solves,
# constraint-space compliance and the deformation Jacobian.
file(GLOB libfem_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(NOT libfem_sources)
  message(STATUS "libfem: no sources yet")
  return()
endif()
add_library(softgrasp_fem ${libfem_sources})
add_library(softgrasp::fem ALIAS softgrasp_fem)
target_include_directories(softgrasp_fem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(softgrasp_fem
  PUBLIC Eigen3::Eigen
  PRIVATE SuiteSparse::CHOLMOD yaml-cpp fmt::fmt softgrasp_warnings)

if(SOFTGRASP_BUILD_TESTS)
  file(GLOB libfem_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/*.cpp)
  softgrasp_add_tests(NAME libfem_tests LABELS libfem SOURCES ${libfem_tests}
                      LIBS softgrasp::fem fmt::fmt)
endif()

if(SOFTGRASP_BUILD_BENCHMARKS)
  file(GLOB libfem_benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  if(libfem_benches)
    add_executable(libfem_bench ${libfem_benches})
    target_link_libraries(libfem_bench PRIVATE softgrasp::fem benchmark::benchmark_main
                                               SuiteSparse::CHOLMOD fmt::fmt softgrasp_warnings)
    target_compile_definitions(libfem_bench PRIVATE SOFTGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
endif()
