# libqp: dense convex QP (active set, warm start) and group-sparse selection.
file(GLOB libqp_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(NOT libqp_sources)
  message(STATUS "libqp: no sources yet")
  return()
endif()
add_library(softgrasp_qp ${libqp_sources})
add_library(softgrasp::qp ALIAS softgrasp_qp)
target_include_directories(softgrasp_qp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(softgrasp_qp
  PUBLIC Eigen3::Eigen
  PRIVATE softgrasp_warnings)

if(SOFTGRASP_BUILD_TESTS)
  file(GLOB libqp_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/*.cpp)
  softgrasp_add_tests(NAME libqp_tests LABELS libqp SOURCES ${libqp_tests}
                      LIBS softgrasp::qp fmt::fmt)
endif()

if(SOFTGRASP_BUILD_BENCHMARKS)
  file(GLOB libqp_benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  if(libqp_benches)
    add_executable(libqp_bench ${libqp_benches})
    target_link_libraries(libqp_bench PRIVATE softgrasp::qp benchmark::benchmark_main fmt::fmt softgrasp_warnings)
    target_compile_definitions(libqp_bench PRIVATE SOFTGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
endif()
