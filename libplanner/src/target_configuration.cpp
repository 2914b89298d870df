#include "softgrasp/planner/target_configuration.hpp"

#include <fmt/format.h>

#include <chrono>
#include <map>

#include "softgrasp/core/error.hpp"

namespace softgrasp::planner {

TargetConfiguration estimate_target_configuration(const fem::Scene& scene, const FeatureTarget& target,
                                                  const TargetConfigurationOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto ms_since = [&] {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  };
  const Eigen::Matrix3Xd& rest = scene.mesh.nodes;
  TargetConfiguration out;
  out.positions = rest;
  if (options.load_steps < 1) {
    throw core::InputError(
        fmt::format("target configuration: load_steps: expected >= 1, got {}", options.load_steps));
  }
  if (target.registered_positions.cols() == rest.cols()) {
    out.positions = target.registered_positions;
    out.from_registration = true;
    out.converged = true;
    out.message = "the registration's deformed model";
    out.elapsed_ms = ms_since();
    return out;
  }

  // The displacement from rest of each prescribed node (mean over the
  // features that land on it).
  std::vector<bool> fixed(static_cast<std::size_t>(rest.cols()), false);
  for (const fem::Index f : scene.fixed_nodes) fixed[static_cast<std::size_t>(f)] = true;
  std::map<fem::Index, std::pair<Eigen::Vector3d, int>> prescribed;
  for (const FeaturePoint& f : target.features) {
    const fem::ConstraintPoint& p = f.point;
    std::size_t heaviest = 0;
    for (std::size_t k = 1; k < 3; ++k) {
      if (p.nodes[k] >= 0 && p.weights[k] > p.weights[heaviest]) heaviest = k;
    }
    const fem::Index node = p.nodes[heaviest];
    if (node < 0 || node >= rest.cols()) {
      throw core::InputError(
          fmt::format("{}: a feature point refers to node index {}, outside the mesh of {} nodes",
                      target.source, node, rest.cols()));
    }
    if (fixed[static_cast<std::size_t>(node)]) continue;  // held at rest anyway
    auto& [sum, count] = prescribed.try_emplace(node, Eigen::Vector3d::Zero(), 0).first->second;
    sum += f.target - p.position(rest);
    ++count;
  }
  fem::Loads loads;
  for (const auto& [node, entry] : prescribed) {
    loads.displacements.push_back({node, entry.first / static_cast<double>(entry.second)});
  }
  out.prescribed_nodes = static_cast<int>(loads.displacements.size());
  fem::StaticSettings settings;
  settings.load_steps = options.load_steps;
  settings.residual_tolerance = options.tolerance;
  settings.displacement_tolerance = options.tolerance;
  const fem::StaticResult r =
      fem::solve_static(scene.mesh, scene.material, scene.fixed_nodes, loads, settings);
  out.newton_iterations = r.total_iterations;
  out.converged = r.converged();
  out.message = r.converged() ? fmt::format("{} feature nodes prescribed, {} Newton iterations",
                                            out.prescribed_nodes, r.total_iterations)
                              : r.message;
  if (out.converged) out.positions = rest + r.displacement;
  out.elapsed_ms = ms_since();
  return out;
}

}  // namespace softgrasp::planner
