// IOK: the key-point CSV and its mapping to feature points.

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>

#include "softgrasp/core/error.hpp"
#include "softgrasp/planner/targets.hpp"
#include "softgrasp/test_support/liver_fixtures.hpp"

namespace softgrasp::planner {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

// Key points on the rest surface (barycentric samples away from the fixed
// region) whose targets are the same material points on the lifted liver.
std::vector<cloud::KeyPoint> lifted_key_points(int count, std::uint64_t seed) {
  const fem::Scene& scene = test_support::liver_scene();
  const auto samples = cloud::sample_surface_points(scene.surface, scene.mesh.nodes, 50 * count, seed);
  const Eigen::Matrix3Xd rest = cloud::surface_point_positions(samples, scene.mesh.nodes);
  const Eigen::Matrix3Xd lifted = cloud::surface_point_positions(samples, test_support::liver_lifted());
  std::vector<fem::Index> pool(samples.size());
  for (std::size_t i = 0; i < pool.size(); ++i) pool[i] = static_cast<fem::Index>(i);
  std::vector<cloud::KeyPoint> out;
  for (const fem::Index i : fem::farthest_point_sampling(rest, pool, count)) {
    out.push_back({rest.col(i), lifted.col(i), static_cast<int>(out.size()) + 2});
  }
  return out;
}

TEST(TargetKeyPointCsv, ParsesCommentsBomSpacesAndBlankLines) {
  const std::string text =
      "\xEF\xBB\xBF# key points of trial 3\n\n X , y,Z,tx,ty,tz\n0.01, 0.02,0.03, 0.01,0.02,0.05\n# a "
      "comment\n"
      "\r\n-1e-2,0,0,-1e-2,0,1e-2\r\n";
  const auto k = cloud::parse_key_points(text, "k.csv");
  ASSERT_EQ(k.size(), 2U);
  EXPECT_EQ(k[0].current, Eigen::Vector3d(0.01, 0.02, 0.03));
  EXPECT_EQ(k[0].target, Eigen::Vector3d(0.01, 0.02, 0.05));
  EXPECT_EQ(k[0].line, 4);
  EXPECT_EQ(k[1].line, 7);
  // Written and read back exactly.
  const auto again = cloud::parse_key_points(cloud::format_key_points(k, "again"), "again.csv");
  ASSERT_EQ(again.size(), 2U);
  EXPECT_EQ(again[1].current, k[1].current);
  EXPECT_EQ(again[1].target, k[1].target);
}

struct BadCsv {
  const char* name;
  std::string text;
  std::vector<std::string> expected;
};

class TargetKeyPointCsvMalformed : public ::testing::TestWithParam<BadCsv> {};

TEST_P(TargetKeyPointCsvMalformed, GivesItsError) {
  const BadCsv& c = GetParam();
  const std::string msg = error_of([&] { (void)cloud::parse_key_points(c.text, "keys.csv"); });
  ASSERT_FALSE(msg.empty()) << c.name;
  EXPECT_THAT(msg, HasSubstr("keys.csv"));
  for (const auto& e : c.expected) EXPECT_THAT(msg, HasSubstr(e)) << c.name;
}

INSTANTIATE_TEST_SUITE_P(
    Inputs, TargetKeyPointCsvMalformed,
    ::testing::Values(
        BadCsv{"Empty", "", {"no header"}}, BadCsv{"OnlyComments", "# x\n\n", {"no header"}},
        BadCsv{"WrongHeader", "x,y,z,dx,dy,dz\n", {"keys.csv:1:", "expected the header 'x,y,z,tx,ty,tz'"}},
        BadCsv{"NoHeader", "0,0,0,0,0,1\n", {"keys.csv:1:", "expected the header"}},
        BadCsv{"TooFewColumns", "x,y,z,tx,ty,tz\n1,2,3,4,5,6\n1,2,3,4,5\n", {"keys.csv:3:", "5 column(s)"}},
        BadCsv{"TooManyColumns", "x,y,z,tx,ty,tz\n1,2,3,4,5,6,7\n", {"keys.csv:2:", "7 column(s)"}},
        BadCsv{"NotANumber", "x,y,z,tx,ty,tz\n\n1,2,3,4,abc,6\n", {"keys.csv:3:", "column 'ty'", "'abc'"}},
        BadCsv{"EmptyField", "x,y,z,tx,ty,tz\n1,,3,4,5,6\n", {"keys.csv:2:", "column 'y'"}},
        BadCsv{"NaN", "x,y,z,tx,ty,tz\nnan,2,3,4,5,6\n", {"keys.csv:2:", "column 'x'", "non-finite"}},
        BadCsv{"Units", "x,y,z,tx,ty,tz\n1m,2,3,4,5,6\n", {"keys.csv:2:", "column 'x'", "'1m'"}}),
    [](const ::testing::TestParamInfo<BadCsv>& p) { return std::string(p.param.name); });

TEST(TargetKeyPoints, ClosestVertexAsThePaper) {
  const fem::Scene& scene = test_support::liver_scene();
  const Eigen::Matrix3Xd& rest = scene.mesh.nodes;
  const auto keys = lifted_key_points(6, 1);
  const FeatureTarget t = key_point_target(scene, keys, "keys.csv");
  EXPECT_EQ(t.kind, TargetKind::kKeyPoints);
  ASSERT_EQ(t.size(), 6);
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const FeaturePoint& f = t.features[i];
    EXPECT_EQ(f.node, fem::closest_surface_node(scene.surface, rest, keys[i].current));
    EXPECT_EQ(f.point.nodes[0], f.node);
    EXPECT_EQ(f.point.weights[0], 1.0);
    EXPECT_EQ(f.current, rest.col(f.node));
    // Default transfer: the vertex moves as its key point does.
    EXPECT_LT((f.displacement() - (keys[i].target - keys[i].current)).norm(), 1e-15);
    EXPECT_EQ(f.lines, std::vector<int>{keys[i].line});
  }
  EXPECT_GT(t.diagnostics.max_feature_offset, 1e-3);  // vertices are not where the markers are
  EXPECT_LT(t.diagnostics.max_surface_distance, 1e-12);
  EXPECT_GT(t.max_displacement(), 1e-3);
  // Stacked vectors and tags for the selection.
  EXPECT_EQ(t.displacement_stacked().size(), 18);
  EXPECT_LT((t.target_stacked() - t.current_stacked() - t.displacement_stacked()).norm(), 1e-15);
  EXPECT_EQ(t.feature_tags(scene.mesh)[0],
            scene.mesh.node_tags[static_cast<std::size_t>(t.features[0].node)]);
  EXPECT_EQ(t.constraint_points().size(), 6U);

  // The literal reading: the vertex is sent to the key point's target.
  KeyPointOptions absolute;
  absolute.transfer = TargetTransfer::kAbsolute;
  const FeatureTarget a = key_point_target(scene, keys, "keys.csv", absolute);
  for (std::size_t i = 0; i < keys.size(); ++i) EXPECT_EQ(a.features[i].target, keys[i].target);
}

TEST(TargetKeyPoints, ClosestBarycentricSurfacePoint) {
  const fem::Scene& scene = test_support::liver_scene();
  const auto keys = lifted_key_points(6, 1);
  KeyPointOptions o;
  o.mapping = FeatureMapping::kClosestSurfacePoint;
  const FeatureTarget t = key_point_target(scene, keys, "keys.csv", o);
  ASSERT_EQ(t.size(), 6);
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const FeaturePoint& f = t.features[i];
    EXPECT_EQ(f.node, -1);
    EXPECT_GE(f.surface.triangle, 0);
    EXPECT_NEAR(f.point.weights[0] + f.point.weights[1] + f.point.weights[2], 1.0, 1e-12);
    // No snapping: the feature point is the key point, and so is its target.
    EXPECT_LT((f.current - keys[i].current).norm(), 1e-12);
    EXPECT_LT((f.target - keys[i].target).norm(), 1e-12);
    EXPECT_LT((f.point.position(scene.mesh.nodes) - f.current).norm(), 1e-15);
    // And on the lifted mesh the same barycentric point is the target.
    EXPECT_LT((f.point.position(test_support::liver_lifted()) - f.target).norm(), 1e-9);
  }
  EXPECT_LT(t.diagnostics.max_feature_offset, 1e-12);
}

TEST(TargetKeyPoints, DuplicatesAreAnErrorOrMerged) {
  const fem::Scene& scene = test_support::liver_scene();
  const fem::Index node = scene.candidate_nodes[3];
  const Eigen::Vector3d p = scene.mesh.nodes.col(node);
  // Two markers 0.2 mm apart along the surface at one vertex.
  const auto at = std::lower_bound(scene.surface.nodes.begin(), scene.surface.nodes.end(), node);
  const Eigen::Vector3d normal = scene.surface.node_normals.col(at - scene.surface.nodes.begin());
  const Eigen::Vector3d along = 1e-4 * normal.unitOrthogonal();
  const std::vector<cloud::KeyPoint> keys{{p + along, p + Eigen::Vector3d(0, 0, 0.01), 2},
                                          {p - along, p + Eigen::Vector3d(0, 0, 0.02), 5}};
  const std::string msg = error_of([&] { (void)key_point_target(scene, keys, "dup.csv"); });
  EXPECT_THAT(
      msg, AllOf(HasSubstr("dup.csv: line 5 and line 2"), HasSubstr("same feature point"),
                 HasSubstr(fmt::format("node tag {}", scene.mesh.node_tags[static_cast<std::size_t>(node)])),
                 HasSubstr("DuplicatePolicy::kMerge")));
  KeyPointOptions merge;
  merge.duplicates = DuplicatePolicy::kMerge;
  const FeatureTarget t = key_point_target(scene, keys, "dup.csv", merge);
  ASSERT_EQ(t.size(), 1);
  EXPECT_EQ(t.diagnostics.merged, 1);
  EXPECT_EQ(t.features[0].lines, (std::vector<int>{2, 5}));
  EXPECT_LT((t.features[0].displacement() - Eigen::Vector3d(0, 0, 0.015)).norm(), 1e-12);
  // Barycentric mapping keeps them apart: they are different surface points.
  KeyPointOptions bary;
  bary.mapping = FeatureMapping::kClosestSurfacePoint;
  EXPECT_EQ(key_point_target(scene, keys, "dup.csv", bary).size(), 2);
}

TEST(TargetKeyPoints, BadKeyPointsAreClearErrors) {
  const fem::Scene& scene = test_support::liver_scene();
  const fem::Index node = scene.candidate_nodes[0];
  const Eigen::Vector3d p = scene.mesh.nodes.col(node);
  EXPECT_THAT(error_of([&] { (void)key_point_target(scene, std::vector<cloud::KeyPoint>{}, "none.csv"); }),
              AllOf(HasSubstr("none.csv"), HasSubstr("0 key point(s), at least 1 needed")));
  KeyPointOptions three;
  three.min_key_points = 3;
  EXPECT_THAT(error_of([&] {
                (void)key_point_target(scene, std::vector<cloud::KeyPoint>{{p, p, 2}}, "one.csv", three);
              }),
              HasSubstr("1 key point(s), at least 3 needed"));
  // 5 cm above the organ: not on the tissue.
  EXPECT_THAT(error_of([&] {
                (void)key_point_target(
                    scene, std::vector<cloud::KeyPoint>{{p + Eigen::Vector3d(0, 0, 0.05), p, 4}}, "far.csv");
              }),
              AllOf(HasSubstr("far.csv: line 4"), HasSubstr("mm from the tissue surface")));
  // Millimetres typed as metres in the target.
  EXPECT_THAT(error_of([&] {
                (void)key_point_target(scene, std::vector<cloud::KeyPoint>{{p, 1000.0 * p, 3}}, "mm.csv");
              }),
              AllOf(HasSubstr("mm.csv: line 3"), HasSubstr("unit or frame")));
  // A fixed node asked to move.
  const fem::Index fixed = scene.fixed_nodes[0];
  const Eigen::Vector3d q = scene.mesh.nodes.col(fixed);
  EXPECT_THAT(error_of([&] {
                (void)key_point_target(scene,
                                       std::vector<cloud::KeyPoint>{{q, q + Eigen::Vector3d(0, 0, 0.01), 6}},
                                       "fixed.csv");
              }),
              AllOf(HasSubstr("fixed.csv: line 6"), HasSubstr("fixed region")));
  // ... but one that stays put is fine (it is a valid constraint).
  EXPECT_EQ(key_point_target(scene, std::vector<cloud::KeyPoint>{{q, q, 6}}, "fixed.csv").size(), 1);
}

TEST(TargetKeyPoints, FeatureCountForTheSelection) {
  const fem::Scene& scene = test_support::liver_scene();
  const FeatureTarget t = key_point_target(scene, lifted_key_points(2, 3), "two.csv");
  EXPECT_NO_THROW(require_feature_count(t, 2, "a two-arm selection"));
  EXPECT_THAT(
      error_of([&] { require_feature_count(t, 20, "the all-candidate QP (n_f ≥ n_g)"); }),
      AllOf(HasSubstr("two.csv: 2 feature point(s)"), HasSubstr("n_f ≥ n_g"), HasSubstr("at least 20")));
}

TEST(TargetKeyPoints, FromFileAndByExtension) {
  const fem::Scene& scene = test_support::liver_scene();
  const auto dir = test_support::test_dir();
  const auto path = dir / "keys.csv";
  test_support::write_text(path, cloud::format_key_points(lifted_key_points(4, 5)));
  const FeatureTarget t = load_target(scene, path);
  EXPECT_EQ(t.size(), 4);
  EXPECT_EQ(t.source, path.string());
  EXPECT_EQ(t.features[0].lines, std::vector<int>{2});
  EXPECT_THAT(error_of([&] { (void)load_target(scene, dir / "keys.json"); }),
              AllOf(HasSubstr("keys.json"), HasSubstr("unknown target file type")));
  EXPECT_THAT(error_of([&] { (void)load_key_point_target(scene, dir / "missing.csv"); }),
              AllOf(HasSubstr("missing.csv"), HasSubstr("cannot open")));
}

}  // namespace
}  // namespace softgrasp::planner
