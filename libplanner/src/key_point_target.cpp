// IOK: key points → feature points on the FE surface → δ_f^r.

#include <fmt/format.h>

#include <chrono>
#include <cmath>

#include "softgrasp/core/error.hpp"
#include "softgrasp/planner/targets.hpp"

namespace softgrasp::planner {

namespace {

// Two surface points closer than this are the same feature point (m).
constexpr double kSamePoint = 1e-9;

std::string where_of(const cloud::KeyPoint& k, std::size_t i) {
  return k.line > 0 ? fmt::format("line {}", k.line) : fmt::format("key point {}", i + 1);
}

std::string describe(const FeaturePoint& f, const fem::TetMesh& mesh) {
  if (f.node >= 0)
    return fmt::format("surface node tag {}", mesh.node_tags[static_cast<std::size_t>(f.node)]);
  return fmt::format("a point of the triangle with node tags {}, {}, {}",
                     mesh.node_tags[static_cast<std::size_t>(f.surface.nodes[0])],
                     mesh.node_tags[static_cast<std::size_t>(f.surface.nodes[1])],
                     mesh.node_tags[static_cast<std::size_t>(f.surface.nodes[2])]);
}

std::string lines_of(const FeaturePoint& f) {
  std::string s;
  for (const int l : f.lines) s += fmt::format("{}{}", s.empty() ? "" : ", ", l);
  return s;
}

}  // namespace

FeatureTarget key_point_target(const fem::Scene& scene, const Eigen::Matrix3Xd& current,
                               std::span<const cloud::KeyPoint> key_points, std::string_view source,
                               const KeyPointOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const fem::TetMesh& mesh = scene.mesh;
  if (options.min_key_points < 1) throw core::InputError("KeyPointOptions.min_key_points: expected ≥ 1");
  if (!(options.max_surface_distance >= 0.0) || !(options.max_displacement >= 0.0)) {
    throw core::InputError(
        "KeyPointOptions: max_surface_distance and max_displacement must be ≥ 0 (0 = automatic)");
  }
  if (current.cols() != mesh.num_nodes() || !current.allFinite()) {
    throw core::InputError(fmt::format("{}: current positions must be 3 × {} and finite (got 3 × {})", source,
                                       mesh.num_nodes(), current.cols()));
  }
  if (static_cast<int>(key_points.size()) < options.min_key_points) {
    throw core::InputError(fmt::format(
        "{}: {} key point(s), at least {} needed (IOK needs one row per key point after the header "
        "x,y,z,tx,ty,tz; a grasp selection for k arms needs at least k feature points)",
        source, key_points.size(), options.min_key_points));
  }
  const double diagonal = cloud::bounding_box(current).diagonal();
  const double max_surface =
      options.max_surface_distance > 0.0 ? options.max_surface_distance : 0.05 * diagonal;
  const double max_motion = options.max_displacement > 0.0 ? options.max_displacement : diagonal;
  std::vector<bool> fixed(static_cast<std::size_t>(mesh.num_nodes()), false);
  for (const fem::Index n : scene.fixed_nodes) fixed[static_cast<std::size_t>(n)] = true;

  FeatureTarget out;
  out.kind = TargetKind::kKeyPoints;
  out.source = std::string(source);
  out.diagnostics.key_points = static_cast<int>(key_points.size());
  std::vector<int> merged_count;
  for (std::size_t i = 0; i < key_points.size(); ++i) {
    const cloud::KeyPoint& k = key_points[i];
    const std::string where = where_of(k, i);
    if (!k.current.allFinite() || !k.target.allFinite()) {
      throw core::InputError(fmt::format("{}: {}: non-finite coordinate", source, where));
    }
    const fem::SurfacePoint hit = fem::closest_surface_point(scene.surface, current, k.current);
    const Eigen::Vector3d on_surface = fem::ConstraintPoint::on_surface(hit).position(current);
    const double distance = (on_surface - k.current).norm();
    if (distance > max_surface) {
      throw core::InputError(fmt::format(
          "{}: {}: key point ({:.4g}, {:.4g}, {:.4g}) m is {:.1f} mm from the tissue surface (limit {:.1f} "
          "mm): "
          "not on the tissue, or another frame or unit (metres, mesh frame expected)?",
          source, where, k.current.x(), k.current.y(), k.current.z(), 1e3 * distance, 1e3 * max_surface));
    }
    const Eigen::Vector3d motion = k.target - k.current;
    if (motion.norm() > max_motion) {
      throw core::InputError(
          fmt::format("{}: {}: the key point moves {:.3g} m, more than the limit {:.3g} m (the mesh's size): "
                      "a unit or frame "
                      "mistake?",
                      source, where, motion.norm(), max_motion));
    }
    out.diagnostics.max_surface_distance = std::max(out.diagnostics.max_surface_distance, distance);

    FeaturePoint f;
    if (options.mapping == FeatureMapping::kClosestVertex) {
      f.node = fem::closest_surface_node(scene.surface, current, k.current);
      f.point = fem::ConstraintPoint::at_node(f.node);
      f.current = current.col(f.node);
    } else {
      f.surface = hit;
      f.point = fem::ConstraintPoint::on_surface(hit);
      f.current = on_surface;
    }
    f.target =
        options.transfer == TargetTransfer::kDisplacement ? Eigen::Vector3d(f.current + motion) : k.target;
    f.lines = {k.line};
    out.diagnostics.max_feature_offset =
        std::max(out.diagnostics.max_feature_offset, (f.current - k.current).norm());

    std::size_t same = out.features.size();
    for (std::size_t j = 0; j < out.features.size(); ++j) {
      const FeaturePoint& g = out.features[j];
      const bool dup = f.node >= 0 ? g.node == f.node : (g.current - f.current).norm() < kSamePoint;
      if (dup) {
        same = j;
        break;
      }
    }
    if (same == out.features.size()) {
      out.features.push_back(std::move(f));
      merged_count.push_back(1);
      continue;
    }
    FeaturePoint& g = out.features[same];
    if (options.duplicates == DuplicatePolicy::kError) {
      throw core::InputError(fmt::format(
          "{}: {} and line {} map to the same feature point ({}): one feature cannot have two targets; "
          "remove one, or merge them (DuplicatePolicy::kMerge averages their targets)",
          source, where, lines_of(g), describe(g, mesh)));
    }
    // Running sum; divided by the count below.
    g.target += f.target;
    g.lines.push_back(k.line);
    ++merged_count[same];
    ++out.diagnostics.merged;
  }
  for (std::size_t j = 0; j < out.features.size(); ++j) {
    FeaturePoint& g = out.features[j];
    g.target /= static_cast<double>(merged_count[j]);
    // A feature held entirely by the fixed region cannot move.
    bool all_fixed = true;
    for (std::size_t a = 0; a < 3; ++a) {
      const fem::Index n = g.point.nodes[a];
      if (n >= 0 && g.point.weights[a] > 0.0) all_fixed = all_fixed && fixed[static_cast<std::size_t>(n)];
    }
    if (all_fixed && g.displacement().norm() > kSamePoint) {
      throw core::InputError(
          fmt::format("{}: line {}: the feature point ({}) is in the scene's fixed region and cannot move, "
                      "but its target is "
                      "{:.2f} mm away",
                      source, lines_of(g), describe(g, mesh), 1e3 * g.displacement().norm()));
    }
  }
  out.diagnostics.elapsed_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return out;
}

FeatureTarget key_point_target(const fem::Scene& scene, std::span<const cloud::KeyPoint> key_points,
                               std::string_view source, const KeyPointOptions& options) {
  return key_point_target(scene, scene.mesh.nodes, key_points, source, options);
}

FeatureTarget load_key_point_target(const fem::Scene& scene, const std::filesystem::path& path,
                                    const KeyPointOptions& options) {
  const std::vector<cloud::KeyPoint> points = cloud::read_key_points(path);
  return key_point_target(scene, points, path.string(), options);
}

}  // namespace softgrasp::planner
