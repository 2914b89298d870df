#include "softgrasp/fem/element_kernels.hpp"

#include <Eigen/SVD>

namespace softgrasp::fem {

TetRestData compute_rest_data(const Matrix34d& X) {
  TetRestData rest;
  Eigen::Matrix3d Dm;
  Dm.col(0) = X.col(1) - X.col(0);
  Dm.col(1) = X.col(2) - X.col(0);
  Dm.col(2) = X.col(3) - X.col(0);
  const double det = Dm.determinant();
  rest.volume = det / 6.0;
  if (det == 0.0 || !std::isfinite(det)) return rest;
  // F = Ds Dm⁻¹ = Σ_{a=1..3} (x_a − x_0) (row a−1 of Dm⁻¹), so g_a for a ≥ 1 is
  // row a−1 of Dm⁻¹ and g_0 = −(g_1 + g_2 + g_3).
  const Eigen::Matrix3d inv = Dm.inverse();
  for (int a = 1; a < 4; ++a) rest.grad.col(a) = inv.row(a - 1).transpose();
  rest.grad.col(0) = -(rest.grad.col(1) + rest.grad.col(2) + rest.grad.col(3));
  return rest;
}

Eigen::Matrix3d rotation_by_svd(const Eigen::Matrix3d& F) {
  if (!F.allFinite()) return Eigen::Matrix3d::Identity();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU();
  const Eigen::Matrix3d V = svd.matrixV();
  if ((U * V.transpose()).determinant() < 0.0) U.col(2) = -U.col(2);  // smallest singular value last
  return U * V.transpose();
}

Eigen::Matrix3d cauchy_stress(const TetRestData& rest, const Matrix34d& x, const MaterialParams& m) {
  const Eigen::Matrix3d F = deformation_gradient(rest, x);
  switch (m.model) {
    case MaterialModel::kLinear: {
      const Eigen::Matrix3d e = 0.5 * (F + F.transpose()) - Eigen::Matrix3d::Identity();
      return linear_stress(e, lame_parameters(m));
    }
    case MaterialModel::kCorotational: {
      const Eigen::Matrix3d R = polar_rotation(F);
      const Eigen::Matrix3d RtF = R.transpose() * F;
      const Eigen::Matrix3d e = 0.5 * (RtF + RtF.transpose()) - Eigen::Matrix3d::Identity();
      return R * linear_stress(e, lame_parameters(m)) * R.transpose();
    }
    case MaterialModel::kNeoHookean: {
      const double J = F.determinant();
      if (!(J > 0.0)) return Eigen::Matrix3d::Constant(std::numeric_limits<double>::quiet_NaN());
      return neo_hookean_pk1(F, neo_hookean_constants(m)) * F.transpose() / J;
    }
  }
  return Eigen::Matrix3d::Constant(std::numeric_limits<double>::quiet_NaN());
}

}  // namespace softgrasp::fem
