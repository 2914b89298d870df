#pragma once
// Random QP families with known classification, and a brute-force
// reference solver for tiny problems, shared by the libqp tests.

#include <Eigen/Dense>
#include <cstdint>
#include <random>
#include <vector>

#include "softgrasp/qp/qp_problem.hpp"

namespace softgrasp::qp::testing {

using Rng = std::mt19937_64;

inline double uniform(Rng& rng, double a, double b) {
  return std::uniform_real_distribution<double>(a, b)(rng);
}
inline double gauss(Rng& rng) { return std::normal_distribution<double>(0.0, 1.0)(rng); }
inline bool coin(Rng& rng, double p) { return uniform(rng, 0.0, 1.0) < p; }

inline Eigen::MatrixXd gaussian_matrix(Eigen::Index r, Eigen::Index c, Rng& rng) {
  Eigen::MatrixXd m(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) m(i, j) = gauss(rng);
  return m;
}

inline Eigen::VectorXd gaussian_vector(Eigen::Index n, Rng& rng) { return gaussian_matrix(n, 1, rng); }

/// Random orthogonal matrix (QR of a Gaussian matrix).
inline Eigen::MatrixXd random_orthogonal(Eigen::Index n, Rng& rng) {
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(gaussian_matrix(n, n, rng));
  return qr.householderQ() * Eigen::MatrixXd::Identity(n, n);
}

/// Q = P diag(lambda) P^T with the first `zero_eigs` eigenvalues zero and the
/// others log-uniform in [1/cond, 1]; returns P so callers can pick null vectors.
inline Eigen::MatrixXd random_psd(Eigen::Index n, Eigen::Index zero_eigs, double cond, Rng& rng,
                                  Eigen::MatrixXd* basis = nullptr) {
  const Eigen::MatrixXd p = random_orthogonal(n, rng);
  Eigen::VectorXd lambda(n);
  for (Eigen::Index i = 0; i < n; ++i)
    lambda(i) = i < zero_eigs ? 0.0 : std::pow(cond, -uniform(rng, 0.0, 1.0));
  Eigen::MatrixXd q = p * lambda.asDiagonal() * p.transpose();
  q = 0.5 * (q + q.transpose()).eval();
  if (basis != nullptr) *basis = p;
  return q;
}

enum class Family : std::uint8_t {
  feasible_pd,   ///< PD Q, random mix of finite/infinite bounds: solvable.
  feasible_psd,  ///< PSD Q, all box bounds finite: solvable.
  degenerate,    ///< PD Q, duplicated rows and many constraints through one point.
  redundant_eq,  ///< Equalities with dependent (consistent) rows.
  infeasible,    ///< A constraint contradicting a positive combination of others.
  unbounded,     ///< PSD Q with a descent recession direction.
  lp_box,        ///< Q = 0 with a finite box: solvable (an LP).
};

struct Generated {
  QpProblem problem;
  Eigen::VectorXd x_feasible;  ///< A feasible point (not for infeasible).
  Eigen::VectorXd direction;   ///< For unbounded: the recession direction.
};

/// Random problem of the family; m_ineq / m_eq are targets (families may add rows).
inline Generated generate(Family family, Eigen::Index n, Eigen::Index m_ineq, Eigen::Index m_eq, Rng& rng) {
  Generated g;
  QpProblem& p = g.problem;
  const Eigen::Index me = std::min(m_eq, n - 1);
  Eigen::MatrixXd basis;
  Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
  switch (family) {
    case Family::feasible_psd:
      p.q = random_psd(n, std::max<Eigen::Index>(1, n / 3), 1e3, rng);
      break;
    case Family::unbounded:
      p.q = random_psd(n, std::max<Eigen::Index>(1, n / 4), 1e3, rng, &basis);
      d = basis.col(0);
      break;
    case Family::lp_box:
      p.q = Eigen::MatrixXd::Zero(n, n);
      break;
    default:
      p.q = random_psd(n, 0, 1e4, rng);
      break;
  }
  const Eigen::VectorXd x0 = gaussian_vector(n, rng);
  g.x_feasible = x0;
  g.direction = d;
  p.c = 3.0 * gaussian_vector(n, rng);
  if (family == Family::unbounded && p.c.dot(d) > -0.5) p.c -= (p.c.dot(d) + 1.0) * d;

  // Box bounds around the feasible point.
  p.lower.resize(n);
  p.upper.resize(n);
  const bool all_finite = family == Family::feasible_psd || family == Family::lp_box;
  for (Eigen::Index i = 0; i < n; ++i) {
    p.lower(i) = x0(i) - uniform(rng, 0.0, 1.0);
    p.upper(i) = x0(i) + uniform(rng, 0.0, 1.0);
    if (!all_finite && coin(rng, 0.3)) p.lower(i) = -kInf;
    if (!all_finite && coin(rng, 0.3)) p.upper(i) = kInf;
    if (family == Family::degenerate && coin(rng, 0.15)) p.lower(i) = p.upper(i) = x0(i);  // fixed variable
    if (family == Family::unbounded) {
      if (d(i) > 1e-12) p.upper(i) = kInf;
      if (d(i) < -1e-12) p.lower(i) = -kInf;
    }
  }

  // General inequalities.
  Eigen::MatrixXd a = gaussian_matrix(m_ineq, n, rng);
  if (family == Family::unbounded) a -= (a * d) * d.transpose() * (coin(rng, 0.5) ? 1.0 : 0.0);
  p.a_ineq = a;
  p.lower_ineq.resize(m_ineq);
  p.upper_ineq.resize(m_ineq);
  const Eigen::VectorXd ax = a * x0;
  for (Eigen::Index j = 0; j < m_ineq; ++j) {
    p.lower_ineq(j) = ax(j) - uniform(rng, 0.0, 1.0);
    p.upper_ineq(j) = ax(j) + uniform(rng, 0.0, 1.0);
    if (coin(rng, 0.3))
      p.lower_ineq(j) = -kInf;
    else if (coin(rng, 0.3))
      p.upper_ineq(j) = kInf;
    if (family == Family::degenerate && coin(rng, 0.3)) p.lower_ineq(j) = p.upper_ineq(j) = ax(j);
    if (family == Family::unbounded) {
      const double ad = a.row(j).dot(d);
      if (ad > 1e-12) p.upper_ineq(j) = kInf;
      if (ad < -1e-12) p.lower_ineq(j) = -kInf;
    }
  }

  // Equalities.
  Eigen::MatrixXd ae = gaussian_matrix(me, n, rng);
  if (family == Family::unbounded) ae -= (ae * d) * d.transpose();
  p.a_eq = ae;
  p.b_eq = ae * x0;

  auto append_ineq = [&](const Eigen::RowVectorXd& row, double lo, double hi) {
    const Eigen::Index m = p.a_ineq.rows();
    p.a_ineq.conservativeResize(m + 1, n);
    p.a_ineq.row(m) = row;
    p.lower_ineq.conservativeResize(m + 1);
    p.upper_ineq.conservativeResize(m + 1);
    p.lower_ineq(m) = lo;
    p.upper_ineq(m) = hi;
  };
  auto append_eq = [&](const Eigen::RowVectorXd& row, double b) {
    const Eigen::Index m = p.a_eq.rows();
    p.a_eq.conservativeResize(m + 1, n);
    p.a_eq.row(m) = row;
    p.b_eq.conservativeResize(m + 1);
    p.b_eq(m) = b;
  };

  if (family == Family::degenerate) {
    // Duplicates of existing rows, and extra rows active at a common point x0.
    for (Eigen::Index j = 0; j < m_ineq && j < 3; ++j)
      append_ineq(p.a_ineq.row(j), p.lower_ineq(j), p.upper_ineq(j));
    const Eigen::Index extra = n + 2;  // more rows through x0 than variables
    for (Eigen::Index j = 0; j < extra; ++j) {
      const Eigen::RowVectorXd row = gaussian_matrix(1, n, rng);
      const double v = row.dot(x0);
      append_ineq(row, coin(rng, 0.5) ? v : -kInf, coin(rng, 0.5) ? v : kInf);
    }
    // Make x0 the unconstrained-ish target so many of them are active.
    p.c = -(p.q * x0) + 0.3 * gaussian_vector(n, rng);
  }
  if (family == Family::redundant_eq && me > 0) {
    append_eq(p.a_eq.row(0), p.b_eq(0));  // duplicate
    const Eigen::RowVectorXd comb = 2.0 * p.a_eq.row(0) - 0.5 * p.a_eq.row(me - 1);
    append_eq(comb, comb.dot(x0));                                // combination
    append_eq(-3.0 * p.a_eq.row(me - 1), -3.0 * p.b_eq(me - 1));  // scaled
  }
  if (family == Family::infeasible) {
    // Row j's upper bound u_j and a new row 2 a_j >= 2 u_j + margin contradict;
    // or, with no general rows, a box-based contradiction.
    const int variant = static_cast<int>(uniform(rng, 0.0, 3.0));
    if (variant == 0 && m_ineq > 0) {
      const Eigen::Index j = 0;
      if (!std::isfinite(p.upper_ineq(j))) p.upper_ineq(j) = ax(j) + 0.5;
      if (p.lower_ineq(j) > p.upper_ineq(j)) p.lower_ineq(j) = -kInf;
      append_ineq(2.0 * p.a_ineq.row(j), 2.0 * p.upper_ineq(j) + uniform(rng, 0.01, 1.0), kInf);
    } else if (variant == 1) {
      // sum_i x_i >= sum_i upper_i + margin with all uppers finite.
      for (Eigen::Index i = 0; i < n; ++i)
        if (!std::isfinite(p.upper(i))) p.upper(i) = x0(i) + 1.0;
      for (Eigen::Index i = 0; i < n; ++i) p.lower(i) = std::min(p.lower(i), p.upper(i));
      append_ineq(Eigen::RowVectorXd::Ones(n), p.upper.sum() + uniform(rng, 0.01, 1.0), kInf);
    } else {
      // Inconsistent equalities: a duplicated row with another right-hand side.
      const Eigen::RowVectorXd row = gaussian_matrix(1, n, rng);
      append_eq(row, row.dot(x0));
      append_eq(0.5 * row, 0.5 * row.dot(x0) + uniform(rng, 0.01, 1.0));
    }
  }
  return g;
}

/// Brute-force reference for tiny problems with positive definite Q:
/// enumerates every active set (each row inactive / at lower / at upper,
/// equalities always), solves the equality-constrained KKT system by a
/// complete orthogonal decomposition, and keeps the KKT points. Returns
/// false when no active set gives a KKT point (the problem is infeasible).
struct BruteForceResult {
  bool feasible = false;
  double objective = 0.0;
  Eigen::VectorXd x;
  int kkt_points = 0;
};

inline BruteForceResult brute_force(const QpProblem& p, double tol = 1e-8) {
  const Eigen::Index n = p.q.rows(), mi = p.a_ineq.rows(), me = p.a_eq.rows();
  const Eigen::Index rows = n + mi;
  Eigen::MatrixXd c_all(rows, n);
  c_all << Eigen::MatrixXd::Identity(n, n), p.a_ineq;
  Eigen::VectorXd lo(rows), hi(rows);
  lo << p.lower, p.lower_ineq;
  hi << p.upper, p.upper_ineq;
  BruteForceResult best;
  std::vector<int> state(static_cast<std::size_t>(rows), 0);  // 0 inactive, 1 lower, 2 upper
  for (;;) {
    // Build and solve the KKT system for this state.
    std::vector<Eigen::Index> act;
    std::vector<double> rhs;
    bool valid = true;
    for (Eigen::Index r = 0; r < rows; ++r) {
      const int s = state[static_cast<std::size_t>(r)];
      if (s == 1 && !std::isfinite(lo(r))) valid = false;
      if (s == 2 && !std::isfinite(hi(r))) valid = false;
      if (s == 2 && lo(r) == hi(r)) valid = false;  // equality rows use state 1 only
      if (s != 0) {
        act.push_back(r);
        rhs.push_back(s == 1 ? lo(r) : hi(r));
      }
    }
    if (valid) {
      const Eigen::Index k = static_cast<Eigen::Index>(act.size()) + me;
      Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(n + k, n + k);
      Eigen::VectorXd b = Eigen::VectorXd::Zero(n + k);
      kkt.topLeftCorner(n, n) = p.q;
      b.head(n) = -p.c;
      for (std::size_t i = 0; i < act.size(); ++i) {
        kkt.block(n + static_cast<Eigen::Index>(i), 0, 1, n) = c_all.row(act[i]);
        kkt.block(0, n + static_cast<Eigen::Index>(i), n, 1) = c_all.row(act[i]).transpose();
        b(n + static_cast<Eigen::Index>(i)) = rhs[i];
      }
      for (Eigen::Index j = 0; j < me; ++j) {
        const Eigen::Index at = n + static_cast<Eigen::Index>(act.size()) + j;
        kkt.block(at, 0, 1, n) = p.a_eq.row(j);
        kkt.block(0, at, n, 1) = p.a_eq.row(j).transpose();
        b(at) = p.b_eq(j);
      }
      Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(kkt);
      const Eigen::VectorXd sol = cod.solve(b);
      const double scale = 1.0 + b.lpNorm<Eigen::Infinity>();
      bool ok = (kkt * sol - b).lpNorm<Eigen::Infinity>() <= tol * scale * 10;
      const Eigen::VectorXd x = sol.head(n);
      // Primal feasibility.
      const Eigen::VectorXd cx = c_all * x;
      for (Eigen::Index r = 0; ok && r < rows; ++r)
        if (cx(r) < lo(r) - tol * scale || cx(r) > hi(r) + tol * scale) ok = false;
      if (ok && me > 0 && (p.a_eq * x - p.b_eq).lpNorm<Eigen::Infinity>() > tol * scale) ok = false;
      // Multiplier signs: the KKT system uses Q x + C^T lambda = -c, lambda = y (OSQP convention):
      // y <= 0 at a lower bound, y >= 0 at an upper bound.
      for (std::size_t i = 0; ok && i < act.size(); ++i) {
        const double y = sol(n + static_cast<Eigen::Index>(i));
        const int s = state[static_cast<std::size_t>(act[i])];
        if (lo(act[i]) == hi(act[i])) continue;
        if (s == 1 && y > tol * scale) ok = false;
        if (s == 2 && y < -tol * scale) ok = false;
      }
      if (ok) {
        const double f = p.objective(x);
        ++best.kkt_points;
        if (!best.feasible || f < best.objective) {
          best.feasible = true;
          best.objective = f;
          best.x = x;
        }
      }
    }
    // Next state (odometer).
    Eigen::Index r = 0;
    while (r < rows && state[static_cast<std::size_t>(r)] == 2) state[static_cast<std::size_t>(r++)] = 0;
    if (r == rows) break;
    ++state[static_cast<std::size_t>(r)];
  }
  return best;
}

}  // namespace softgrasp::qp::testing
