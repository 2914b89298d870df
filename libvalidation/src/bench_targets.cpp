// The benchmark's random targets (bench_protocol.hpp): seeded force draws
// on random candidates, and the forward Neo-Hookean solve that turns them
// into a target, by libfem or by CalculiX.

#include <fmt/format.h>

#include <algorithm>
#include <random>

#include "softgrasp/core/error.hpp"
#include "softgrasp/sim/synthetic_target.hpp"
#include "softgrasp/validation/bench_protocol.hpp"
#include "softgrasp/validation/calculix.hpp"

namespace softgrasp::validation {

std::string_view to_string(TargetSource source) {
  switch (source) {
    case TargetSource::kLibfem:
      return "libfem";
    case TargetSource::kCalculix:
      return "calculix";
    case TargetSource::kFile:
      return "file";
  }
  return "?";
}

std::optional<TargetSource> parse_target_source(std::string_view name) {
  if (name == "libfem") return TargetSource::kLibfem;
  if (name == "calculix") return TargetSource::kCalculix;
  return std::nullopt;
}

ForcedLoad draw_forced_load(const fem::Scene& scene, const Eigen::MatrixXd& w_cc, std::uint64_t seed,
                            int index, int arms, const ForceDraw& draw) {
  const int n_c = static_cast<int>(scene.candidate_nodes.size());
  if (arms < 1 || arms > n_c)
    throw core::InputError(fmt::format("bench: arms {}: expected 1..{}", arms, n_c));
  if (w_cc.rows() != 3 * n_c || w_cc.cols() != 3 * n_c) {
    throw core::InputError(
        fmt::format("bench: W_cc is {}x{}, expected {}x{}", w_cc.rows(), w_cc.cols(), 3 * n_c, 3 * n_c));
  }
  if (!(draw.min_displacement_fraction > 0.0) ||
      draw.max_displacement_fraction < draw.min_displacement_fraction) {
    throw core::InputError(
        "bench: force draw: expected 0 < min_displacement_fraction <= max_displacement_fraction");
  }
  // Trial `index` has its own generator: the draws depend on (seed, index)
  // only, not on the source or on the trials before it.
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32U),
                    static_cast<std::uint32_t>(index), 0x5eedU};
  std::mt19937_64 rng(seq);
  const Eigen::Vector3d lo = scene.mesh.nodes.rowwise().minCoeff();
  const Eigen::Vector3d hi = scene.mesh.nodes.rowwise().maxCoeff();
  const double diagonal = (hi - lo).norm();

  std::vector<int> pool(static_cast<std::size_t>(n_c));
  for (int c = 0; c < n_c; ++c) pool[static_cast<std::size_t>(c)] = c;
  ForcedLoad load;
  for (int a = 0; a < arms; ++a) {
    std::uniform_int_distribution<int> pick(a, n_c - 1);
    std::swap(pool[static_cast<std::size_t>(a)], pool[static_cast<std::size_t>(pick(rng))]);
  }
  load.candidates.assign(pool.begin(), pool.begin() + arms);
  std::sort(load.candidates.begin(), load.candidates.end());
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> fraction(draw.min_displacement_fraction,
                                                  draw.max_displacement_fraction);
  for (const int c : load.candidates) {
    Eigen::Vector3d n;
    do {
      n = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    } while (n.norm() < 1e-6);
    n.normalize();
    // Linear displacement of c per newton along n (m/N).
    const double per_newton = (w_cc.block<3, 3>(3 * c, 3 * c) * n).norm();
    const double wanted = fraction(rng) * diagonal;
    load.forces.emplace_back(n * (wanted / std::max(per_newton, 1e-12)));
  }
  return load;
}

planner::FeatureTarget forced_target(const fem::Scene& scene, const ForcedLoad& load, TargetSource source,
                                     const BenchOptions& options, int index) {
  fem::MaterialParams material = scene.material;
  material.model = fem::MaterialModel::kNeoHookean;
  std::vector<fem::NodalForce> forces;
  for (std::size_t i = 0; i < load.candidates.size(); ++i) {
    forces.push_back(
        {scene.candidate_nodes.at(static_cast<std::size_t>(load.candidates[i])), load.forces[i]});
  }
  if (source == TargetSource::kFile)
    throw core::InputError("bench: a forced target needs source libfem or calculix");
  if (source == TargetSource::kLibfem) {
    sim::SyntheticTarget t =
        sim::make_synthetic_target(scene, forces, material, {}, options.forces.load_steps);
    t.target.source = fmt::format("bench target {} (libfem, neohookean)", index);
    return std::move(t.target);
  }
  validation::CalculixCase c;
  c.material = material;
  c.fixed_nodes = scene.fixed_nodes;
  for (const fem::NodalForce& f : forces)
    c.nodal_forces[scene.mesh.node_tags[static_cast<std::size_t>(f.node)]] = f.force;
  c.step.nonlinear = true;
  const std::string job = fmt::format("{}_t{}", scene.name, index);
  const validation::CalculixSolution s =
      validation::solve_with_calculix(options.calculix_dir / job, "job", scene.mesh, c);
  const Eigen::Matrix3Xd deformed = scene.mesh.nodes + s.displacement;
  return sim::node_target(scene, scene.feature_nodes, scene.mesh.nodes, deformed,
                          fmt::format("bench target {} (calculix, neo hooke)", index));
}

}  // namespace softgrasp::validation
