# libcloud: point clouds and their files (PLY, PCD, XYZ), nearest-neighbour
# search and local planes, closest points on a triangle surface, Chamfer
# distances, rigid ICP.
softgrasp_add_library(cloud
  SOURCES src/chamfer.cpp src/icp.cpp src/kd_tree.cpp src/key_points.cpp src/pcd_io.cpp src/ply_io.cpp src/point_cloud.cpp
          src/point_cloud_io.cpp src/surface_locator.cpp src/xyz_io.cpp
  PUBLIC softgrasp::core softgrasp::fem Eigen3::Eigen
  PRIVATE fmt::fmt)

if(SOFTGRASP_BUILD_TESTS)
  softgrasp_add_tests(NAME cloud_tests LABELS cloud planner
    SOURCES test/cloud_geometry_test.cpp test/cloud_icp_test.cpp test/cloud_io_test.cpp
    LIBS softgrasp::cloud fmt::fmt)
endif()
