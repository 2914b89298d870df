// k-d tree, surface locator and Chamfer distance against brute force and
// sets with known answers.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "softgrasp/cloud/chamfer.hpp"
#include "softgrasp/cloud/kd_tree.hpp"
#include "softgrasp/cloud/surface_locator.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/compliance.hpp"
#include "softgrasp/test_support/liver_fixtures.hpp"

namespace softgrasp::cloud {
namespace {

Eigen::Matrix3Xd random_points(int n, std::uint64_t seed, double scale = 0.1) {
  SplitMix64 rng(seed);
  Eigen::Matrix3Xd p(3, n);
  for (int i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) p(a, i) = scale * (rng.uniform() - 0.5);
  }
  return p;
}

TEST(CloudThinning, KeepsAnOrderedDeterministicSubsetOfTheRequestedSize) {
  Eigen::Matrix3Xd p(3, 1000);
  for (int i = 0; i < 1000; ++i) p.col(i) = Eigen::Vector3d(i, 2.0 * i, -i);
  const Eigen::Matrix3Xd a = thinned(p, 300, 5);
  ASSERT_EQ(a.cols(), 300);
  for (Eigen::Index j = 1; j < a.cols(); ++j) EXPECT_LT(a(0, j - 1), a(0, j));  // in order, no repeats
  for (Eigen::Index j = 0; j < a.cols(); ++j) EXPECT_EQ(a.col(j), p.col(static_cast<Eigen::Index>(a(0, j))));
  EXPECT_EQ(thinned(p, 300, 5), a);
  EXPECT_NE(thinned(p, 300, 6), a);
  // Spread over the whole cloud, not its first part.
  EXPECT_GT(a(0, a.cols() - 1), 900.0);
  EXPECT_LT(a(0, 0), 100.0);
  EXPECT_EQ(thinned(p, 1000, 5), p);
  EXPECT_EQ(thinned(p, 5000, 5), p);
}

TEST(CloudKdTree, NearestAndKNearestMatchBruteForce) {
  const Eigen::Matrix3Xd p = random_points(2000, 1);
  const KdTree tree(p);
  ASSERT_EQ(tree.size(), 2000);
  const Eigen::Matrix3Xd q = random_points(200, 2, 0.12);
  std::vector<KdTree::Neighbor> knn(7);
  for (Eigen::Index i = 0; i < q.cols(); ++i) {
    const Eigen::VectorXd d2 = (p.colwise() - q.col(i)).colwise().squaredNorm();
    std::vector<double> sorted(d2.data(), d2.data() + d2.size());
    std::sort(sorted.begin(), sorted.end());
    const KdTree::Neighbor nn = tree.nearest(q.col(i));
    EXPECT_DOUBLE_EQ(nn.squared_distance, sorted[0]);
    EXPECT_DOUBLE_EQ(d2[nn.index], sorted[0]);
    ASSERT_EQ(tree.nearest_k(q.col(i), knn), 7U);
    for (std::size_t k = 0; k < 7; ++k) EXPECT_DOUBLE_EQ(knn[k].squared_distance, sorted[k]);
  }
}

TEST(CloudKdTree, RadiusAndSmallOrEmptyTrees) {
  const Eigen::Matrix3Xd p = random_points(500, 3);
  const KdTree tree(p);
  const Eigen::Vector3d c(0.01, -0.02, 0.0);
  std::vector<KdTree::Neighbor> hits;
  tree.within_radius(c, 0.02, hits);
  const auto expected = ((p.colwise() - c).colwise().norm().array() <= 0.02).count();
  EXPECT_EQ(static_cast<Eigen::Index>(hits.size()), expected);
  EXPECT_TRUE(std::is_sorted(hits.begin(), hits.end(), [](const auto& a, const auto& b) {
    return a.squared_distance < b.squared_distance;
  }));

  const KdTree empty{Eigen::Matrix3Xd(3, 0)};
  EXPECT_EQ(empty.nearest(c).index, -1);
  std::vector<KdTree::Neighbor> out(3);
  EXPECT_EQ(empty.nearest_k(c, out), 0U);
  KdTree two{random_points(2, 4)};
  EXPECT_EQ(two.nearest_k(c, out), 2U);  // fewer points than asked for
  const KdTree moved = std::move(two);
  EXPECT_EQ(moved.size(), 2);
}

TEST(CloudKdTree, PcaNormalsOfAPlane) {
  // Points on the plane z = 0.3 x (normal ∝ (−0.3, 0, 1)).
  Eigen::Matrix3Xd p = random_points(400, 5);
  p.row(2) = 0.3 * p.row(0);
  const Eigen::Matrix3Xd n = estimate_normals(KdTree(p), 8);
  const Eigen::Vector3d truth = Eigen::Vector3d(-0.3, 0, 1).normalized();
  for (Eigen::Index i = 0; i < n.cols(); ++i) EXPECT_NEAR(std::abs(n.col(i).dot(truth)), 1.0, 1e-9);
}

TEST(CloudSurfaceLocator, MatchesBruteForceOnTheLiver) {
  const fem::Scene& scene = test_support::liver_scene();
  const Eigen::Matrix3Xd& x = test_support::liver_lifted();
  const SurfaceLocator locator(scene.surface, x);
  EXPECT_EQ(locator.num_triangles(), scene.surface.triangles.size());
  const Eigen::Matrix3Xd q = random_points(300, 6, 0.3);
  for (Eigen::Index i = 0; i < q.cols(); ++i) {
    const SurfaceHit hit = locator.closest(q.col(i));
    const fem::SurfacePoint ref = fem::closest_surface_point(scene.surface, x, q.col(i));
    const Eigen::Vector3d ref_pos = fem::ConstraintPoint::on_surface(ref).position(x);
    EXPECT_NEAR(std::sqrt(hit.squared_distance), (ref_pos - q.col(i)).norm(), 1e-12);
    EXPECT_NEAR(hit.point.barycentric.sum(), 1.0, 1e-12);
    EXPECT_LT((fem::ConstraintPoint::on_surface(hit.point).position(x) - hit.position).norm(), 1e-12);
  }
  // Points sampled on the surface are found on it.
  const Eigen::Matrix3Xd on = test_support::surface_cloud(x, 200, 9);
  for (Eigen::Index i = 0; i < on.cols(); ++i) EXPECT_LT(locator.closest(on.col(i)).squared_distance, 1e-24);
}

TEST(Chamfer, KnownSets) {
  Eigen::Matrix3Xd a(3, 1);
  a << 0, 0, 0;
  Eigen::Matrix3Xd b(3, 2);
  b << 1, 3,  //
      0, 0,   //
      0, 0;
  const ChamferResult r = chamfer_distance(a, b);
  EXPECT_DOUBLE_EQ(r.a_to_b, 1.0);
  EXPECT_DOUBLE_EQ(r.b_to_a, 2.0);  // (1 + 3) / 2
  EXPECT_DOUBLE_EQ(r.distance, 1.5);
  EXPECT_DOUBLE_EQ(r.max_a_to_b, 1.0);
  EXPECT_DOUBLE_EQ(r.max_b_to_a, 3.0);
  const ChamferResult s = chamfer_distance(b, a);  // symmetric
  EXPECT_DOUBLE_EQ(s.distance, r.distance);
  EXPECT_DOUBLE_EQ(s.a_to_b, r.b_to_a);

  // Four points on a line against one point near the first.
  Eigen::Matrix3Xd g(3, 4);
  g << 0, 1, 2, 3,  //
      0, 0, 0, 0,   //
      0, 0, 0, 0;
  Eigen::Matrix3Xd h(3, 1);
  h << 0.25, 0, 0;
  const ChamferResult t = chamfer_distance(g, h);
  EXPECT_DOUBLE_EQ(t.a_to_b, (0.25 + 0.75 + 1.75 + 2.75) / 4);
  EXPECT_DOUBLE_EQ(t.b_to_a, 0.25);
  EXPECT_DOUBLE_EQ(t.distance, 0.5 * (1.375 + 0.25));
  EXPECT_DOUBLE_EQ(chamfer_distance(g, g).distance, 0.0);
}

TEST(Chamfer, MatchesBruteForce) {
  const Eigen::Matrix3Xd a = random_points(700, 7);
  const Eigen::Matrix3Xd b = random_points(300, 8);
  double ab = 0.0;
  for (Eigen::Index i = 0; i < a.cols(); ++i) ab += (b.colwise() - a.col(i)).colwise().norm().minCoeff();
  double ba = 0.0;
  for (Eigen::Index i = 0; i < b.cols(); ++i) ba += (a.colwise() - b.col(i)).colwise().norm().minCoeff();
  const ChamferResult r = chamfer_distance(a, b);
  EXPECT_NEAR(r.a_to_b, ab / 700, 1e-15);
  EXPECT_NEAR(r.b_to_a, ba / 300, 1e-15);
  EXPECT_NEAR(r.distance, 0.5 * (ab / 700 + ba / 300), 1e-15);
}

TEST(Chamfer, CloudToSurface) {
  const fem::Scene& scene = test_support::liver_scene();
  const Eigen::Matrix3Xd& rest = scene.mesh.nodes;
  const Eigen::Matrix3Xd cloud = test_support::surface_cloud(rest, 4000, 3);
  const ChamferResult r = chamfer_to_surface(cloud, scene.surface, rest);
  EXPECT_LT(r.a_to_b, 1e-12);  // samples of the surface lie on it
  EXPECT_GT(r.b_to_a, 0.0);    // vertices to a discrete cloud: ≈ half its spacing
  EXPECT_LT(r.b_to_a, 3e-3);
  // The same cloud shifted by 2 mm along z: the cloud → surface mean
  // distance is at most 2 mm, and most of it where the surface faces ±z.
  Eigen::Matrix3Xd up = cloud;
  up.row(2).array() += 2e-3;
  const ChamferResult s = chamfer_to_surface(up, scene.surface, rest);
  EXPECT_GT(s.a_to_b, 0.5e-3);
  EXPECT_LE(s.a_to_b, 2e-3 + 1e-12);
  EXPECT_LE(s.max_a_to_b, 2e-3 + 1e-12);
  EXPECT_THROW((void)chamfer_distance(Eigen::Matrix3Xd(3, 0), cloud), core::InputError);
  EXPECT_THROW((void)chamfer_to_surface(Eigen::Matrix3Xd(3, 0), scene.surface, rest), core::InputError);
}

}  // namespace
}  // namespace softgrasp::cloud
