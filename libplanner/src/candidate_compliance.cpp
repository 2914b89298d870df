#include "softgrasp/planner/candidate_compliance.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <string>

#include "softgrasp/core/error.hpp"

namespace softgrasp::planner {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) noexcept {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::string scene_name(const fem::Scene& scene) {
  return scene.path.empty() ? scene.name : scene.path.string();
}

}  // namespace

void check_grasp_nodes(const fem::Scene& scene, std::span<const fem::Index> nodes, std::string_view what) {
  const std::string name = scene_name(scene);
  if (nodes.empty())
    throw core::InputError(fmt::format("{}: {}: expected at least one grasp node", name, what));
  std::vector<fem::Index> seen;
  for (const fem::Index node : nodes) {
    if (node < 0 || node >= scene.mesh.num_nodes()) {
      throw core::InputError(fmt::format("{}: {}: node index {} is out of range (the mesh has {} nodes)",
                                         name, what, node, scene.mesh.num_nodes()));
    }
    const fem::Tag tag = scene.mesh.node_tags[static_cast<std::size_t>(node)];
    if (std::binary_search(scene.fixed_nodes.begin(), scene.fixed_nodes.end(), node)) {
      throw core::InputError(fmt::format(
          "{}: {}: node {} is a fixed node of the scene; a grasp point must be free to move (expected a free "
          "surface node, e.g. one of the scene's candidates)",
          name, what, tag));
    }
    if (std::find(seen.begin(), seen.end(), node) != seen.end()) {
      throw core::InputError(
          fmt::format("{}: {}: node {} is listed twice (expected distinct grasp nodes)", name, what, tag));
    }
    seen.push_back(node);
  }
}

CandidateCompliance::CandidateCompliance(const fem::Scene& scene, std::vector<fem::ConstraintPoint> features,
                                         std::span<const fem::Index> candidates)
    : CandidateCompliance(scene, scene.material, std::move(features), candidates) {}

CandidateCompliance::CandidateCompliance(const fem::Scene& scene, const fem::MaterialParams& material,
                                         std::vector<fem::ConstraintPoint> features,
                                         std::span<const fem::Index> candidates) {
  const auto t0 = std::chrono::steady_clock::now();
  if (candidates.empty()) candidates = scene.candidate_nodes;
  check_grasp_nodes(scene, candidates, "candidates");
  if (features.empty()) {
    throw core::InputError(
        fmt::format("{}: the target has no feature point (expected at least one)", scene_name(scene)));
  }
  candidates_.assign(candidates.begin(), candidates.end());
  std::vector<fem::ConstraintPoint> grasps;
  grasps.reserve(candidates_.size());
  for (const fem::Index c : candidates_) grasps.push_back(fem::ConstraintPoint::at_node(c));
  model_ = std::make_unique<fem::Model>(scene.mesh, material, scene.fixed_nodes);
  workspace_ = std::make_unique<fem::Workspace>(*model_);
  compliance_ =
      std::make_unique<fem::Compliance>(*model_, *workspace_, std::move(features), std::move(grasps));
  // Warm the per-step path once (CHOLMOD's arena, the solve workspace).
  (void)compute_at_rest();
  secant_fc_.resize(compliance_->w_fg().rows(), compliance_->w_fg().cols());
  secant_cc_.resize(compliance_->w_gg().rows(), compliance_->w_gg().cols());
  setup_ms_ = ms_since(t0);
}

CandidateCompliance::CandidateCompliance(CandidateCompliance&&) noexcept = default;
CandidateCompliance& CandidateCompliance::operator=(CandidateCompliance&&) noexcept = default;
CandidateCompliance::~CandidateCompliance() = default;

fem::StepStatus CandidateCompliance::compute(const Eigen::Matrix3Xd& x) noexcept {
  const auto t0 = std::chrono::steady_clock::now();
  secant_ = false;
  if (x.cols() != workspace_->positions().cols()) return fem::StepStatus::kInvalidArgument;
  workspace_->positions() = x;
  const fem::StepStatus s = fem::control_step(*model_, *workspace_, *compliance_);
  compute_ms_ = ms_since(t0);
  return s;
}

fem::StepStatus CandidateCompliance::compute_at_rest() noexcept {
  const auto t0 = std::chrono::steady_clock::now();
  secant_ = false;
  workspace_->reset_positions();
  const fem::StepStatus s = fem::control_step(*model_, *workspace_, *compliance_);
  compute_ms_ = ms_since(t0);
  return s;
}

fem::StepStatus CandidateCompliance::compute_secant(const Eigen::Matrix3Xd& x_target) noexcept {
  const auto t0 = std::chrono::steady_clock::now();
  fem::StepStatus s = compute(x_target);
  if (s != fem::StepStatus::kOk) return s;
  secant_fc_ = compliance_->w_fg();
  secant_cc_ = compliance_->w_gg();
  s = compute_at_rest();
  if (s != fem::StepStatus::kOk) return s;
  secant_fc_ = 0.5 * (secant_fc_ + compliance_->w_fg());
  secant_cc_ = 0.5 * (secant_cc_ + compliance_->w_gg());
  secant_ = true;
  compute_ms_ = ms_since(t0);
  return s;
}

}  // namespace softgrasp::planner
