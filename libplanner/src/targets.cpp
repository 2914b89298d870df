// FeatureTarget accessors and the by-extension loader.

#include "softgrasp/planner/targets.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>

#include "softgrasp/core/error.hpp"

namespace softgrasp::planner {

std::vector<fem::ConstraintPoint> FeatureTarget::constraint_points() const {
  std::vector<fem::ConstraintPoint> out;
  out.reserve(features.size());
  for (const FeaturePoint& f : features) out.push_back(f.point);
  return out;
}

Eigen::VectorXd FeatureTarget::current_stacked() const {
  Eigen::VectorXd v(3 * size());
  for (int i = 0; i < size(); ++i) v.segment<3>(3 * i) = features[static_cast<std::size_t>(i)].current;
  return v;
}

Eigen::VectorXd FeatureTarget::target_stacked() const {
  Eigen::VectorXd v(3 * size());
  for (int i = 0; i < size(); ++i) v.segment<3>(3 * i) = features[static_cast<std::size_t>(i)].target;
  return v;
}

Eigen::VectorXd FeatureTarget::displacement_stacked() const { return target_stacked() - current_stacked(); }

std::vector<fem::Tag> FeatureTarget::feature_tags(const fem::TetMesh& mesh) const {
  std::vector<fem::Tag> out;
  out.reserve(features.size());
  for (const FeaturePoint& f : features) {
    fem::Index n = f.node;
    if (n < 0) {
      const auto& w = f.point.weights;
      const auto k = static_cast<std::size_t>(std::max_element(w.begin(), w.end()) - w.begin());
      n = f.point.nodes[k];
    }
    out.push_back(mesh.node_tags[static_cast<std::size_t>(n)]);
  }
  return out;
}

double FeatureTarget::max_displacement() const {
  double m = 0.0;
  for (const FeaturePoint& f : features) m = std::max(m, f.displacement().norm());
  return m;
}

void require_feature_count(const FeatureTarget& target, int needed, std::string_view purpose) {
  if (target.size() < needed) {
    throw core::InputError(fmt::format("{}: {} feature point(s), but {} needs at least {}", target.source,
                                       target.size(), purpose, needed));
  }
}

FeatureTarget load_target(const fem::Scene& scene, const std::filesystem::path& path,
                          const KeyPointOptions& key_options, const CloudTargetOptions& cloud_options) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".csv") return load_key_point_target(scene, path, key_options);
  if (cloud::cloud_format_from_path(path)) return load_cloud_target(scene, path, cloud_options);
  throw core::InputError(
      fmt::format("{}: unknown target file type '{}' (.csv key points, or a .ply, .pcd, .xyz, .txt "
                  "point cloud)",
                  path.string(), path.extension().string()));
}

}  // namespace softgrasp::planner
