#include "libfem/fem_step.hpp"

#include <algorithm>
#include <limits>

namespace softgrasp::fem {
namespace {

inline void gather_element(const Eigen::Matrix3Xd& x, const std::array<Index, 4>& tet, Matrix34d& xe) {
  for (int a = 0; a < 4; ++a) xe.col(a) = x.col(tet[static_cast<std::size_t>(a)]);
}

inline bool inverted(const Matrix34d& xe) {
  const Eigen::Vector3d e1 = xe.col(1) - xe.col(0);
  const Eigen::Vector3d e2 = xe.col(2) - xe.col(0);
  const Eigen::Vector3d e3 = xe.col(3) - xe.col(0);
  return !(e1.dot(e2.cross(e3)) > 0.0);
}

inline void scatter_element(const Model& model, Index t, const Matrix12d& Ke, double* values) {
  for (const BlockScatter& s : model.scatter(t)) {
    const int r0 = 3 * s.row;
    const int c0 = 3 * s.col;
    if (s.row == s.col) {
      for (int d = 0; d < 3; ++d) {
        double* v = values + s.pos[static_cast<std::size_t>(d)];
        for (int i = d; i < 3; ++i) v[i] += Ke(r0 + i, c0 + d);
      }
    } else {
      for (int d = 0; d < 3; ++d) {
        double* v = values + s.pos[static_cast<std::size_t>(d)];
        v[0] += Ke(r0, c0 + d);
        v[1] += Ke(r0 + 1, c0 + d);
        v[2] += Ke(r0 + 2, c0 + d);
      }
    }
  }
}

template <MaterialModel kLaw>
StepStatus assemble_law(const Model& model, Workspace& ws, bool with_stiffness, CorotationalTangent tangent) {
  const TetMesh& mesh = model.mesh();
  const Eigen::Matrix3Xd& x = ws.positions();
  Eigen::Matrix3Xd& f = ws.internal_forces();
  f.setZero();
  std::span<double> values = ws.stiffness_values();
  if (with_stiffness) std::fill(values.begin(), values.end(), 0.0);
  std::vector<Eigen::Matrix3d>& rotations = ws.rotations();
  const LameParameters lame = model.lame();
  const NeoHookeanConstants nh = model.neo_hookean();
  Matrix34d xe;
  Matrix34d fe;
  Matrix12d Ke;
  Matrix12d* K = with_stiffness ? &Ke : nullptr;
  int num_inverted = 0;
  double energy = 0.0;
  const Index num_tets = model.num_tets();
  for (Index t = 0; t < num_tets; ++t) {
    const auto& tet = mesh.tets[static_cast<std::size_t>(t)];
    const TetRestData& rest = model.rest(t);
    gather_element(x, tet, xe);
    double e = 0.0;
    if constexpr (kLaw == MaterialModel::kLinear) {
      if (inverted(xe)) ++num_inverted;
      linear_element(rest, xe, lame, fe, K, &e);
    } else if constexpr (kLaw == MaterialModel::kCorotational) {
      if (inverted(xe)) ++num_inverted;
      Eigen::Matrix3d R;
      corotational_element(rest, xe, lame, R, fe, K, &e, tangent);
      if (with_stiffness) rotations[static_cast<std::size_t>(t)] = R;
    } else {
      if (!neo_hookean_element(rest, xe, nh, &e, fe, K)) {
        ws.set_num_inverted(1);
        ws.set_strain_energy(std::numeric_limits<double>::infinity());
        return StepStatus::kInvertedElement;
      }
    }
    energy += e;
    for (int a = 0; a < 4; ++a) f.col(tet[static_cast<std::size_t>(a)]) += fe.col(a);
    if (with_stiffness) scatter_element(model, t, Ke, values.data());
  }
  ws.set_num_inverted(num_inverted);
  ws.set_strain_energy(energy);
  return StepStatus::kOk;
}

}  // namespace

std::string_view to_string(StepStatus status) {
  switch (status) {
    case StepStatus::kOk:
      return "ok";
    case StepStatus::kInvertedElement:
      return "inverted element";
    case StepStatus::kNotPositiveDefinite:
      return "stiffness not positive definite";
    case StepStatus::kFactorizationFailed:
      return "factorisation failed";
    case StepStatus::kSolveFailed:
      return "solve failed";
    case StepStatus::kComplianceNotPositiveDefinite:
      return "grasp compliance W_gg not positive definite";
    case StepStatus::kWrongModel:
      return "workspace built for another model";
    case StepStatus::kInvalidArgument:
      return "argument of the wrong size";
  }
  return "unknown";
}

StepStatus assemble(const Model& model, Workspace& ws, bool with_stiffness, CorotationalTangent tangent) noexcept {
  if (&ws.model() != &model) return StepStatus::kWrongModel;
  switch (model.material().model) {
    case MaterialModel::kLinear:
      return assemble_law<MaterialModel::kLinear>(model, ws, with_stiffness, tangent);
    case MaterialModel::kCorotational:
      return assemble_law<MaterialModel::kCorotational>(model, ws, with_stiffness, tangent);
    case MaterialModel::kNeoHookean:
      return assemble_law<MaterialModel::kNeoHookean>(model, ws, with_stiffness, tangent);
  }
  return StepStatus::kFactorizationFailed;
}

StepStatus factorize(const Model& model, Workspace& ws) noexcept {
  if (&ws.model() != &model) return StepStatus::kWrongModel;
  switch (ws.solver().factorize(ws.stiffness_values())) {
    case FactorStatus::kOk:
      return StepStatus::kOk;
    case FactorStatus::kNotPositiveDefinite:
      return StepStatus::kNotPositiveDefinite;
    case FactorStatus::kFailed:
      return StepStatus::kFactorizationFailed;
  }
  return StepStatus::kFactorizationFailed;
}

void gather_free(const Model& model, const Eigen::Matrix3Xd& nodal, Eigen::Ref<Eigen::VectorXd> reduced) noexcept {
  const std::vector<Index>& free_nodes = model.free_nodes();
  for (std::size_t k = 0; k < free_nodes.size(); ++k) {
    reduced.segment<3>(static_cast<Eigen::Index>(3 * k)) = nodal.col(free_nodes[k]);
  }
}

void scatter_add_free(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& reduced, double scale,
                      Eigen::Matrix3Xd& nodal) noexcept {
  const std::vector<Index>& free_nodes = model.free_nodes();
  for (std::size_t k = 0; k < free_nodes.size(); ++k) {
    nodal.col(free_nodes[k]) += scale * reduced.segment<3>(static_cast<Eigen::Index>(3 * k));
  }
}

}  // namespace softgrasp::fem
