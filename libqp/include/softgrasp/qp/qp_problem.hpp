#pragma once
// A dense convex QP, as owned data: the convenient form for tests, tools
// and setup. The solver itself keeps its own preallocated copy.
//
//   minimise   1/2 x^T Q x + c^T x
//   subject to lower <= x <= upper                 (box, +-inf allowed)
//              lower_ineq <= A_ineq x <= upper_ineq (general, +-inf allowed)
//              A_eq x = b_eq

#include <Eigen/Core>
#include <limits>

namespace softgrasp::qp {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

struct QpDimensions {
  Eigen::Index n = 0;       ///< Number of variables.
  Eigen::Index m_ineq = 0;  ///< Rows of A_ineq (two-sided general constraints).
  Eigen::Index m_eq = 0;    ///< Rows of A_eq.
  friend bool operator==(const QpDimensions&, const QpDimensions&) = default;
};

struct QpProblem {
  Eigen::MatrixXd q;           ///< n x n, symmetric positive semidefinite.
  Eigen::VectorXd c;           ///< n.
  Eigen::VectorXd lower;       ///< n, may hold -inf.
  Eigen::VectorXd upper;       ///< n, may hold +inf.
  Eigen::MatrixXd a_ineq;      ///< m_ineq x n.
  Eigen::VectorXd lower_ineq;  ///< m_ineq, may hold -inf.
  Eigen::VectorXd upper_ineq;  ///< m_ineq, may hold +inf.
  Eigen::MatrixXd a_eq;        ///< m_eq x n.
  Eigen::VectorXd b_eq;        ///< m_eq.

  /// A problem of the given size with Q = 0, c = 0, A = 0, infinite bounds
  /// and b_eq = 0, to be filled in.
  [[nodiscard]] static QpProblem zeros(const QpDimensions& dims) {
    QpProblem p;
    p.q = Eigen::MatrixXd::Zero(dims.n, dims.n);
    p.c = Eigen::VectorXd::Zero(dims.n);
    p.lower = Eigen::VectorXd::Constant(dims.n, -kInf);
    p.upper = Eigen::VectorXd::Constant(dims.n, kInf);
    p.a_ineq = Eigen::MatrixXd::Zero(dims.m_ineq, dims.n);
    p.lower_ineq = Eigen::VectorXd::Constant(dims.m_ineq, -kInf);
    p.upper_ineq = Eigen::VectorXd::Constant(dims.m_ineq, kInf);
    p.a_eq = Eigen::MatrixXd::Zero(dims.m_eq, dims.n);
    p.b_eq = Eigen::VectorXd::Zero(dims.m_eq);
    return p;
  }

  [[nodiscard]] QpDimensions dimensions() const { return {q.rows(), a_ineq.rows(), a_eq.rows()}; }

  /// Objective value 1/2 x^T Q x + c^T x.
  [[nodiscard]] double objective(const Eigen::VectorXd& x) const { return 0.5 * x.dot(q * x) + c.dot(x); }
};

}  // namespace softgrasp::qp
