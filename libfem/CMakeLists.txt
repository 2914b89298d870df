# libfem: tetrahedral meshes and their files, materials, assembly, CHOLMOD
# solves, the static Newton solver, constraint-space compliance W and the
# deformation Jacobian J, scenes.
softgrasp_add_library(fem
  SOURCES src/cholmod_solver.cpp src/compliance.cpp src/dense_blas.cpp src/element_kernels.cpp src/fem_model.cpp
          src/fem_step.cpp src/fem_workspace.cpp src/gmsh_reader.cpp src/material.cpp src/mesh.cpp
          src/mesh_checks.cpp src/mesh_generators.cpp src/mesh_io.cpp src/mesh_quality.cpp
          src/mesh_topology.cpp src/sampling.cpp src/scene.cpp src/static_solver.cpp src/surface.cpp
          src/tetgen_reader.cpp src/von_mises.cpp src/vtu_writer.cpp
  PUBLIC softgrasp::core Eigen3::Eigen
  PRIVATE SuiteSparse::CHOLMOD fmt::fmt)

if(SOFTGRASP_BUILD_TESTS)
  softgrasp_add_tests(NAME libfem_tests LABELS libfem
    SOURCES test/fem_alloc_test.cpp test/fem_compliance_test.cpp test/fem_element_test.cpp test/fem_model_test.cpp
            test/fem_static_test.cpp test/mesh_checks_test.cpp test/mesh_gmsh_test.cpp test/mesh_malformed_test.cpp
            test/mesh_quality_test.cpp test/mesh_tetgen_test.cpp test/mesh_vtu_test.cpp test/scene_errors_test.cpp
            test/scene_shipped_test.cpp test/surface_extract_test.cpp test/surface_query_test.cpp
    LIBS softgrasp::fem fmt::fmt)
endif()

if(SOFTGRASP_BUILD_BENCHMARKS)
  add_executable(libfem_bench bench/fem_core_bench.cpp)
  target_link_libraries(libfem_bench PRIVATE softgrasp::fem benchmark::benchmark_main SuiteSparse::CHOLMOD fmt::fmt
                                             softgrasp_warnings)
  target_compile_definitions(libfem_bench PRIVATE SOFTGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
