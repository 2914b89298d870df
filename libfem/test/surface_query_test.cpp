// Closest surface point / node and farthest-point sampling.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <vector>

#include "mesh_test_support.hpp"
#include "softgrasp/fem/mesh_io.hpp"
#include "softgrasp/fem/surface.hpp"
#include "softgrasp/test_support/alloc_counter.hpp"

namespace softgrasp::fem {
namespace {

Eigen::Vector3d position(const SurfacePoint& p, const Eigen::Matrix3Xd& x) {
  return p.barycentric(0) * x.col(p.nodes[0]) + p.barycentric(1) * x.col(p.nodes[1]) +
         p.barycentric(2) * x.col(p.nodes[2]);
}

class SurfaceQuery : public ::testing::Test {
 protected:
  void SetUp() override {
    mesh_ = testing::kuhn_cube(2, 0.5);  // [0, 1]^3
    validate_mesh(mesh_);
    surface_ = extract_surface(mesh_);
  }
  TetMesh mesh_;
  SurfaceMesh surface_;
};

TEST_F(SurfaceQuery, ClosestPointOnFacesEdgesAndCorners) {
  struct Probe {
    Eigen::Vector3d p;
    Eigen::Vector3d expected;
  };
  const std::vector<Probe> probes{
      {{2.0, 0.3, 0.6}, {1.0, 0.3, 0.6}},      // off a face
      {{0.3, 0.6, -4.0}, {0.3, 0.6, 0.0}},     // below the bottom
      {{2.0, 2.0, 2.0}, {1.0, 1.0, 1.0}},      // off a corner
      {{-1.0, -1.0, 0.25}, {0.0, 0.0, 0.25}},  // off an edge
      {{0.5, 0.5, 0.1}, {0.5, 0.5, 0.0}},      // inside, nearest the bottom
      {{0.25, 0.5, 0.5}, {0.0, 0.5, 0.5}},     // inside, nearest x = 0
      {{1.0, 0.5, 0.5}, {1.0, 0.5, 0.5}},      // on the surface
  };
  for (const auto& probe : probes) {
    const SurfacePoint q = closest_surface_point(surface_, mesh_.nodes, probe.p);
    ASSERT_GE(q.triangle, 0);
    EXPECT_EQ(q.nodes, surface_.triangles[static_cast<std::size_t>(q.triangle)]);
    EXPECT_NEAR(q.barycentric.sum(), 1.0, 1e-14);
    EXPECT_GE(q.barycentric.minCoeff(), -1e-14);
    EXPECT_NEAR((position(q, mesh_.nodes) - probe.expected).norm(), 0.0, 1e-14) << probe.p.transpose();
  }
}

// Against brute force over a fine barycentric sampling of every triangle:
// the exact answer is never farther than the best sample, and the best
// sample is at most the sampling resolution away from it.
TEST_F(SurfaceQuery, ClosestPointMatchesDenseSampling) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coord(-0.5, 1.5);
  constexpr int kSteps = 40;
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::Vector3d p(coord(rng), coord(rng), coord(rng));
    const SurfacePoint q = closest_surface_point(surface_, mesh_.nodes, p);
    const double exact = (position(q, mesh_.nodes) - p).norm();
    double sampled = std::numeric_limits<double>::infinity();
    for (const auto& tri : surface_.triangles) {
      for (int i = 0; i <= kSteps; ++i) {
        for (int j = 0; i + j <= kSteps; ++j) {
          const double u = static_cast<double>(i) / kSteps;
          const double v = static_cast<double>(j) / kSteps;
          const Eigen::Vector3d s = (1 - u - v) * mesh_.nodes.col(tri[0]) + u * mesh_.nodes.col(tri[1]) +
                                    v * mesh_.nodes.col(tri[2]);
          sampled = std::min(sampled, (s - p).norm());
        }
      }
    }
    EXPECT_LE(exact, sampled + 1e-14);
    EXPECT_GE(exact, sampled - 0.5 * 0.7071 / kSteps * 1.01);  // half a sample spacing of a 0.5-leg triangle
  }
}

TEST_F(SurfaceQuery, ClosestPointUsesTheGivenPositionsAndDoesNotAllocate) {
  Eigen::Matrix3Xd moved = mesh_.nodes;
  moved.row(0).array() += 10.0;  // translated by 10 m along x
  const Eigen::Vector3d p(12.0, 0.3, 0.6);
  SurfacePoint q;
  {
    softgrasp::test_support::AllocationCounter counter;
    q = closest_surface_point(surface_, moved, p);
    const Index n = closest_surface_node(surface_, moved, p);
    EXPECT_EQ(counter.allocations(), 0U);
    EXPECT_EQ(moved.col(n), Eigen::Vector3d(11.0, 0.5, 0.5));
  }
  EXPECT_NEAR((position(q, moved) - Eigen::Vector3d(11.0, 0.3, 0.6)).norm(), 0.0, 1e-14);
}

TEST_F(SurfaceQuery, ClosestNodeIsASurfaceNodeWithTiesToTheLowestIndex) {
  // The cube centre (an interior node) is equidistant from the 6 face centres.
  const Eigen::Vector3d centre(0.5, 0.5, 0.5);
  const Index n = closest_surface_node(surface_, mesh_.nodes, centre);
  EXPECT_TRUE(std::binary_search(surface_.nodes.begin(), surface_.nodes.end(), n));
  EXPECT_NEAR((mesh_.nodes.col(n) - centre).norm(), 0.5, 1e-15);
  Index lowest = std::numeric_limits<Index>::max();
  for (Index v : surface_.nodes) {
    if (std::abs((mesh_.nodes.col(v) - centre).norm() - 0.5) < 1e-15) lowest = std::min(lowest, v);
  }
  EXPECT_EQ(n, lowest);
  EXPECT_EQ(mesh_.nodes.col(closest_surface_node(surface_, mesh_.nodes, Eigen::Vector3d(1.1, -0.2, 0.9))),
            Eigen::Vector3d(1.0, 0.0, 1.0));
}

TEST(SurfaceSampling, FarthestPointSamplingOnALine) {
  Eigen::Matrix3Xd x = Eigen::Matrix3Xd::Zero(3, 11);
  for (int i = 0; i < 11; ++i) x(0, i) = i;  // 0..10 on the x axis
  std::vector<Index> pool(11);
  for (int i = 0; i < 11; ++i) pool[static_cast<std::size_t>(i)] = i;
  // Centroid 5: both ends are farthest, the first in the pool wins (0);
  // then 10; then the middle 5.
  EXPECT_EQ(farthest_point_sampling(x, pool, 3), (std::vector<Index>{0, 10, 5}));
  EXPECT_EQ(farthest_point_sampling(x, pool, 1), (std::vector<Index>{0}));
  const auto all = farthest_point_sampling(x, pool, 11);
  EXPECT_EQ(std::set<Index>(all.begin(), all.end()).size(), 11U);
}

TEST(SurfaceSampling, FarthestPointSamplingOnTheSphereIsSpreadAndDeterministic) {
  const TetMesh mesh = read_mesh(testing::data_path("sphere_msh41.msh"));
  const SurfaceMesh s = extract_surface(mesh);
  const auto a = farthest_point_sampling(mesh.nodes, s.nodes, 20);
  const auto b = farthest_point_sampling(mesh.nodes, s.nodes, 20);
  EXPECT_EQ(a, b);
  ASSERT_EQ(a.size(), 20U);
  EXPECT_EQ(std::set<Index>(a.begin(), a.end()).size(), 20U);
  for (Index v : a) EXPECT_TRUE(std::binary_search(s.nodes.begin(), s.nodes.end(), v));
  // Spread: 20 evenly spread points on a sphere of radius r = 0.05 are
  // about 0.04 apart (the sphere's 132 nodes are ~0.025 apart).
  const auto min_gap = [&mesh](const std::vector<Index>& pts) {
    double gap = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < pts.size(); ++i) {
      for (std::size_t j = i + 1; j < pts.size(); ++j) {
        gap = std::min(gap, (mesh.nodes.col(pts[i]) - mesh.nodes.col(pts[j])).norm());
      }
    }
    return gap;
  };
  EXPECT_GT(min_gap(a), 0.025);
  // Each further point maximises the distance to those already chosen.
  for (std::size_t k = 1; k < a.size(); ++k) {
    double chosen_distance = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < k; ++j) {
      chosen_distance = std::min(chosen_distance, (mesh.nodes.col(a[k]) - mesh.nodes.col(a[j])).norm());
    }
    for (Index v : s.nodes) {
      double d = std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < k; ++j) d = std::min(d, (mesh.nodes.col(v) - mesh.nodes.col(a[j])).norm());
      EXPECT_LE(d, chosen_distance + 1e-15);
    }
  }
}

TEST(SurfaceSamplingDeathTest, CountBeyondThePoolIsACallerBug) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  Eigen::Matrix3Xd x = Eigen::Matrix3Xd::Zero(3, 2);
  const std::vector<Index> pool{0, 1};
  EXPECT_DEATH(static_cast<void>(farthest_point_sampling(x, pool, 3)), "invariant");
  EXPECT_DEATH(static_cast<void>(farthest_point_sampling(x, pool, 0)), "invariant");
}

}  // namespace
}  // namespace softgrasp::fem
