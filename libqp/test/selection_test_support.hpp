#pragma once
// Random grasp-selection instances and a brute-force reference.

#include <Eigen/Dense>
#include <vector>

#include "qp_test_support.hpp"
#include "softgrasp/qp/group_selection.hpp"

namespace softgrasp::qp::testing {

struct SelectionInstance {
  Eigen::MatrixXd w;  // m x 3n
  Eigen::VectorXd e;  // m
};

/// Gaussian W; e = a random k-group combination plus noise.
inline SelectionInstance gaussian_instance(Eigen::Index m, Eigen::Index n, int k, Rng& rng) {
  SelectionInstance s{gaussian_matrix(m, 3 * n, rng), Eigen::VectorXd::Zero(m)};
  for (int j = 0; j < k; ++j) {
    const Eigen::Index g = static_cast<Eigen::Index>(uniform(rng, 0.0, static_cast<double>(n) - 1e-9));
    s.e += s.w.middleCols(3 * g, 3) * gaussian_vector(3, rng);
  }
  s.e += 0.3 * gaussian_vector(m, rng) * std::sqrt(static_cast<double>(k));
  return s;
}

/// Compliance-like W: m/3 features and n candidates on the unit sphere,
/// block (f, g) = exp(-|p_f - c_g|^2 / 0.5) (I + 0.2 A_fg) with A_fg
/// random; neighbouring candidates have strongly correlated columns, which
/// is what makes greedy choices go wrong. e is a k-group combination plus noise.
inline SelectionInstance kernel_instance(Eigen::Index m, Eigen::Index n, int k, Rng& rng) {
  const Eigen::Index nf = m / 3;
  auto sphere = [&] {
    Eigen::Vector3d v(gauss(rng), gauss(rng), gauss(rng));
    return Eigen::Vector3d(v.normalized());
  };
  std::vector<Eigen::Vector3d> pf, pc;
  for (Eigen::Index f = 0; f < nf; ++f) pf.push_back(sphere());
  for (Eigen::Index g = 0; g < n; ++g) pc.push_back(sphere());
  SelectionInstance s{Eigen::MatrixXd::Zero(3 * nf, 3 * n), Eigen::VectorXd::Zero(3 * nf)};
  for (Eigen::Index f = 0; f < nf; ++f)
    for (Eigen::Index g = 0; g < n; ++g) {
      const double kappa = std::exp(-(pf[f] - pc[g]).squaredNorm() / 0.5);
      s.w.block<3, 3>(3 * f, 3 * g) =
          kappa * (Eigen::Matrix3d::Identity() + 0.2 * Eigen::Matrix3d(gaussian_matrix(3, 3, rng)));
    }
  for (int j = 0; j < k; ++j) {
    const Eigen::Index g = static_cast<Eigen::Index>(uniform(rng, 0.0, static_cast<double>(n) - 1e-9));
    s.e += s.w.middleCols(3 * g, 3) * gaussian_vector(3, rng);
  }
  s.e += 0.05 * s.e.norm() / std::sqrt(static_cast<double>(s.e.size())) * gaussian_vector(s.e.size(), rng);
  return s;
}

/// f(S) by a dense QR least-squares solve of [W_S; sqrt(ridge) I] x = [e; 0].
inline double brute_fit(const SelectionInstance& s, const std::vector<int>& groups, double ridge) {
  const Eigen::Index m = s.w.rows(), d = 3 * static_cast<Eigen::Index>(groups.size());
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(m + d, d);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(m + d);
  for (std::size_t j = 0; j < groups.size(); ++j) a.block(0, 3 * j, m, 3) = s.w.middleCols(3 * groups[j], 3);
  a.bottomRows(d) = std::sqrt(ridge) * Eigen::MatrixXd::Identity(d, d);
  b.head(m) = s.e;
  const Eigen::VectorXd x = a.completeOrthogonalDecomposition().solve(b);
  return (a * x - b).squaredNorm();
}

/// Calls visit(subset) for every k-subset of {0..n-1}.
template <typename F>
void for_each_subset(int n, int k, F&& visit) {
  std::vector<int> idx(static_cast<std::size_t>(k));
  for (int i = 0; i < k; ++i) idx[static_cast<std::size_t>(i)] = i;
  for (;;) {
    visit(idx);
    int i = k - 1;
    while (i >= 0 && idx[static_cast<std::size_t>(i)] == n - k + i) --i;
    if (i < 0) return;
    ++idx[static_cast<std::size_t>(i)];
    for (int j = i + 1; j < k; ++j)
      idx[static_cast<std::size_t>(j)] = idx[static_cast<std::size_t>(j - 1)] + 1;
  }
}

}  // namespace softgrasp::qp::testing
