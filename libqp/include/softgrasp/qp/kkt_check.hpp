#pragma once
// Independent checks of a QP solution against the problem data, for tests
// and benchmarks (allocates; not for the control loop). They recompute
// everything from QpProblem, so they do not trust the solver's own residuals.

#include <Eigen/Core>

#include "softgrasp/qp/qp_problem.hpp"

namespace softgrasp::qp {

/// KKT residuals in the OSQP multiplier convention (see active_set_solver.hpp).
/// Each is relative: divided by (1 + the largest term it is made of).
struct KktReport {
  double stationarity = 0.0;        ///< ||Q x + c + y_box + A^T y_ineq + A_eq^T y_eq||_inf
  double primal_feasibility = 0.0;  ///< max violation of the constraints
  double dual_feasibility = 0.0;    ///< max wrong-sign multiplier (y > 0 at u = inf, y < 0 at l = inf)
  double complementarity = 0.0;     ///< max |y_i| * distance of row i to the bound y_i acts on
  [[nodiscard]] double worst() const;
  [[nodiscard]] bool ok(double tol) const { return worst() <= tol; }
};

KktReport check_kkt(const QpProblem& p, const Eigen::VectorXd& x, const Eigen::VectorXd& y_box,
                    const Eigen::VectorXd& y_ineq, const Eigen::VectorXd& y_eq);

/// Farkas certificate of primal infeasibility (y with C^T y = 0 and
/// u^T max(y, 0) + l^T min(y, 0) < 0, y of the OSQP sign convention).
struct InfeasibilityReport {
  double ct_y = 0.0;                 ///< ||C^T y||_inf / ||y||_inf
  double support = 0.0;              ///< (u^T max(y,0) + l^T min(y,0)) / ||y||_inf; must be < 0
  bool uses_infinite_bound = false;  ///< y has weight on an infinite side (invalid)
  [[nodiscard]] bool ok(double tol) const { return !uses_infinite_bound && ct_y <= tol && support < -tol; }
};

InfeasibilityReport check_primal_infeasibility(const QpProblem& p, const Eigen::VectorXd& y_box,
                                               const Eigen::VectorXd& y_ineq, const Eigen::VectorXd& y_eq);

/// Certificate of unboundedness: d with Q d = 0, c^T d < 0, d in the recession cone.
struct UnboundednessReport {
  double qd = 0.0;    ///< ||Q d||_inf / (max|Q| ||d||_inf)
  double cd = 0.0;    ///< c^T d / (||c||_inf ||d||_inf); must be < 0
  double cone = 0.0;  ///< worst recession-cone violation / ||d||_inf (row-norm relative)
  [[nodiscard]] bool ok(double tol) const { return qd <= tol && cd < -tol && cone <= tol; }
};

UnboundednessReport check_dual_infeasibility(const QpProblem& p, const Eigen::VectorXd& d);

}  // namespace softgrasp::qp
