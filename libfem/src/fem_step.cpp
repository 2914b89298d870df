#include "softgrasp/fem/fem_step.hpp"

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

// Adds the 3×3 blocks of one element's tangent into the CSC values, block
// (row a, col b) given entry-wise by `entry(a, b, i, d)` = K_ab(i, d).
template <class Entry>
inline void scatter_blocks(const Model& model, Index t, double* values, const Entry& entry) {
  for (const BlockScatter& s : model.scatter(t)) {
    const int a = s.row;
    const int b = s.col;
    if (a == b) {
      for (int d = 0; d < 3; ++d) {
        double* v = values + s.pos[static_cast<std::size_t>(d)];
        for (int i = d; i < 3; ++i) v[i] += entry(a, b, i, d);
      }
    } else {
      for (int d = 0; d < 3; ++d) {
        double* v = values + s.pos[static_cast<std::size_t>(d)];
        v[0] += entry(a, b, 0, d);
        v[1] += entry(a, b, 1, d);
        v[2] += entry(a, b, 2, d);
      }
    }
  }
}

inline double linear_energy(const Eigen::Matrix3d& e, const LameParameters& p, double volume) {
  return volume * (p.mu * e.squaredNorm() + 0.5 * p.lambda * e.trace() * e.trace());
}

// Fused per-element work for linear and corotational elements (SOFA tangent):
// f_a = V R σ(ε) g_a and K_ab = V (λ r_a r_bᵀ + μ r_b r_aᵀ + μ (g_a·g_b) I),
// r = R g (R = I for the linear law), written straight into the CSC values.
// The same formulas as linear_element / corotational_element.
template <bool kRotate>
inline double fused_linear(const Model& model, Index t, const TetRestData& rest, const Matrix34d& xe,
                           const LameParameters& p, bool with_stiffness, double* values, Eigen::Matrix3d& R,
                           Matrix34d& fe) {
  const Eigen::Matrix3d F = xe * rest.grad.transpose();
  Eigen::Matrix3d e;
  if constexpr (kRotate) {
    R = polar_rotation(F);
    const Eigen::Matrix3d RtF = R.transpose() * F;
    e = 0.5 * (RtF + RtF.transpose()) - Eigen::Matrix3d::Identity();
  } else {
    R.setIdentity();
    e = 0.5 * (F + F.transpose()) - Eigen::Matrix3d::Identity();
  }
  const Eigen::Matrix3d sigma = linear_stress(e, p);
  if constexpr (kRotate) {
    fe.noalias() = (rest.volume * (R * sigma)) * rest.grad;
  } else {
    fe.noalias() = (rest.volume * sigma) * rest.grad;
  }
  if (with_stiffness) {
    Matrix34d r;
    if constexpr (kRotate) {
      r.noalias() = R * rest.grad;
    } else {
      r = rest.grad;
    }
    const double vl = rest.volume * p.lambda;
    const double vm = rest.volume * p.mu;
    scatter_blocks(model, t, values, [&](int a, int b, int i, int d) {
      const double diag = i == d ? vm * rest.grad.col(a).dot(rest.grad.col(b)) : 0.0;
      return vl * r(i, a) * r(d, b) + vm * r(i, b) * r(d, a) + diag;
    });
  }
  return linear_energy(e, p, rest.volume);
}

// Fused Neo-Hookean element (see neo_hookean_element for the formulas).
// Returns false for det F ≤ 0.
inline bool fused_neo_hookean(const Model& model, Index t, const TetRestData& rest, const Matrix34d& xe,
                              const NeoHookeanConstants& c, bool with_stiffness, double* values,
                              Matrix34d& fe, double& energy) {
  const Eigen::Matrix3d F = xe * rest.grad.transpose();
  Eigen::Matrix3d cof;
  cof.col(0) = F.col(1).cross(F.col(2));
  cof.col(1) = F.col(2).cross(F.col(0));
  cof.col(2) = F.col(0).cross(F.col(1));
  const double J = F.col(0).dot(cof.col(0));
  if (!(J > 0.0)) return false;
  const Eigen::Matrix3d G = cof / J;
  const double a = std::pow(J, -2.0 / 3.0);
  const double i1 = F.squaredNorm();
  const double inv_d1 = 1.0 / c.d1;
  energy = rest.volume * (c.c10 * (a * i1 - 3.0) + (J - 1.0) * (J - 1.0) * inv_d1);
  Matrix34d pg;
  Matrix34d qg;
  pg.noalias() = F * rest.grad;
  qg.noalias() = G * rest.grad;
  const double beta = -2.0 / 3.0 * c.c10 * a * i1 + 2.0 * inv_d1 * (J * J - J);
  fe = rest.volume * (2.0 * c.c10 * a * pg + beta * qg);
  if (with_stiffness) {
    const double v = rest.volume;
    const double c1 = v * 2.0 * c.c10 * a;
    const double c2 = v * (-4.0 / 3.0) * c.c10 * a;
    const double c3 = v * (4.0 / 9.0 * c.c10 * a * i1 + 2.0 * inv_d1 * (2.0 * J * J - J));
    const double c4 = v * (2.0 / 3.0 * c.c10 * a * i1 - 2.0 * inv_d1 * (J * J - J));
    scatter_blocks(model, t, values, [&](int a_, int b, int i, int d) {
      const double diag = i == d ? c1 * rest.grad.col(a_).dot(rest.grad.col(b)) : 0.0;
      return diag + c2 * (pg(i, a_) * qg(d, b) + qg(i, a_) * pg(d, b)) + c3 * qg(i, a_) * qg(d, b) +
             c4 * qg(i, b) * qg(d, a_);
    });
  }
  return true;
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
  const bool consistent = kLaw == MaterialModel::kCorotational && tangent == CorotationalTangent::kConsistent;
  Matrix34d xe;
  Matrix34d fe;
  Matrix12d Ke;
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
      Eigen::Matrix3d R;
      e = fused_linear<false>(model, t, rest, xe, lame, with_stiffness, values.data(), R, fe);
    } else if constexpr (kLaw == MaterialModel::kCorotational) {
      if (inverted(xe)) ++num_inverted;
      Eigen::Matrix3d& R = rotations[static_cast<std::size_t>(t)];
      if (consistent) {
        corotational_element(rest, xe, lame, R, fe, with_stiffness ? &Ke : nullptr, &e, tangent);
        if (with_stiffness) scatter_element(model, t, Ke, values.data());
      } else {
        e = fused_linear<true>(model, t, rest, xe, lame, with_stiffness, values.data(), R, fe);
      }
    } else {
      if (!fused_neo_hookean(model, t, rest, xe, nh, with_stiffness, values.data(), fe, e)) {
        ws.set_num_inverted(1);
        ws.set_strain_energy(std::numeric_limits<double>::infinity());
        return StepStatus::kInvertedElement;
      }
    }
    energy += e;
    for (int a = 0; a < 4; ++a) f.col(tet[static_cast<std::size_t>(a)]) += fe.col(a);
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

StepStatus assemble(const Model& model, Workspace& ws, bool with_stiffness,
                    CorotationalTangent tangent) noexcept {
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

void gather_free(const Model& model, const Eigen::Matrix3Xd& nodal,
                 Eigen::Ref<Eigen::VectorXd> reduced) noexcept {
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
