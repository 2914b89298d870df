# planner: targets (key points, point clouds, registration), grasp selection
# and the closed-loop validation simulation (issue 4).
file(GLOB planner_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(NOT planner_sources)
  message(STATUS "planner: no sources yet")
  return()
endif()
add_library(softgrasp_planner ${planner_sources})
add_library(softgrasp::planner ALIAS softgrasp_planner)
target_include_directories(softgrasp_planner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                             PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(softgrasp_planner
  PUBLIC softgrasp::fem softgrasp::qp Eigen3::Eigen
  PRIVATE fmt::fmt softgrasp_warnings)

if(SOFTGRASP_BUILD_TESTS)
  file(GLOB planner_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/*.cpp)
  softgrasp_add_tests(NAME planner_tests LABELS planner SOURCES ${planner_tests}
                      LIBS softgrasp::planner fmt::fmt)
endif()

if(SOFTGRASP_BUILD_BENCHMARKS)
  file(GLOB planner_benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  if(planner_benches)
    add_executable(planner_bench ${planner_benches})
    target_link_libraries(planner_bench PRIVATE softgrasp::planner benchmark::benchmark_main fmt::fmt softgrasp_warnings)
    target_compile_definitions(planner_bench PRIVATE SOFTGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
endif()
