#include "softgrasp/sim/synthetic_target.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "softgrasp/core/error.hpp"

namespace softgrasp::sim {

planner::FeatureTarget node_target(const fem::Scene& scene, std::span<const fem::Index> nodes,
                                   const Eigen::Matrix3Xd& current, const Eigen::Matrix3Xd& target,
                                   std::string source) {
  if (current.cols() != scene.mesh.num_nodes() || target.cols() != scene.mesh.num_nodes()) {
    throw core::InputError(
        fmt::format("{}: expected positions for {} nodes", source, scene.mesh.num_nodes()));
  }
  planner::FeatureTarget t;
  t.kind = planner::TargetKind::kKeyPoints;
  t.source = std::move(source);
  for (const fem::Index n : nodes) {
    if (n < 0 || n >= scene.mesh.num_nodes()) {
      throw core::InputError(fmt::format("{}: feature node index {} out of range", t.source, n));
    }
    planner::FeaturePoint f;
    f.point = fem::ConstraintPoint::at_node(n);
    f.node = n;
    f.current = current.col(n);
    f.target = target.col(n);
    t.features.push_back(f);
  }
  return t;
}

SyntheticTarget make_synthetic_target(const fem::Scene& scene, std::span<const fem::NodalForce> forces,
                                      const fem::MaterialParams& material,
                                      std::span<const fem::Index> feature_nodes, int load_steps) {
  if (feature_nodes.empty()) feature_nodes = scene.feature_nodes;
  fem::Loads loads;
  loads.forces.assign(forces.begin(), forces.end());
  fem::StaticSettings settings;
  settings.load_steps = std::max(1, load_steps);
  fem::StaticResult r = fem::solve_static(scene.mesh, material, scene.fixed_nodes, loads, settings);
  if (!r.converged()) {
    throw core::InputError(
        fmt::format("synthetic target on {}: the forward solve did not converge: {}", scene.name, r.message));
  }
  SyntheticTarget out;
  out.deformed = scene.mesh.nodes + r.displacement;
  std::string source =
      fmt::format("synthetic target ({} force(s), {})", forces.size(), fem::to_string(material.model));
  out.target = node_target(scene, feature_nodes, scene.mesh.nodes, out.deformed, std::move(source));
  out.report = static_cast<fem::StaticReport>(r);
  return out;
}

}  // namespace softgrasp::sim
