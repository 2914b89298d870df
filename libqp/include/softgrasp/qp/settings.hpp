#pragma once
// Solver settings with defaults (OSQP style). All tolerances are
// dimensionless or in the units of the problem data; see each field.

namespace softgrasp::qp {

struct Settings {
  /// Absolute tolerance on the primal residual (max constraint violation)
  /// and on the dual residual ||Qx + c + C^T y||_inf.
  double eps_abs = 1e-9;
  /// Relative tolerance: residuals are accepted below
  /// eps_abs + eps_rel * scale, scale = largest term of the residual.
  double eps_rel = 1e-9;
  /// Residuals above the strict tolerance but below
  /// eps_inaccurate * (1 + scale) give Status::solved_inaccurate.
  double eps_inaccurate = 1e-6;
  /// Relative tolerance of the dual-infeasibility (unboundedness) certificate:
  /// ||Q d|| <= eps * ||Q|| ||d||, c^T d < -eps ||c|| ||d||, d in the recession cone.
  double eps_dual_infeasible = 1e-7;
  /// A new constraint normal whose component outside the span of the active
  /// normals (in the Q^{-1} metric) is below this fraction is linearly dependent.
  double dependency_tolerance = 1e-10;
  /// Q is treated as positive definite when its Cholesky factor exists and
  /// min(L_jj^2) >= pd_pivot_ratio * max(Q_jj); otherwise Q is treated as
  /// semidefinite and solved by proximal-point iterations on Q + rho I.
  double pd_pivot_ratio = 1e-10;
  /// rho = psd_regularization * max(Q_jj) (or psd_regularization if Q = 0).
  /// Also the tolerance of the PSD test: Q + rho I must be Cholesky-factorable.
  double psd_regularization = 1e-7;
  /// Limit on active-set changes (adds, drops, partial steps) per solve;
  /// 0 selects 20 * (n + m_ineq + m_eq) + 100.
  int max_iterations = 0;
  /// Limit on proximal-point outer iterations (semidefinite Q only).
  int max_proximal_iterations = 200;
  /// Wall-time limit of one solve in seconds; 0 or negative disables it.
  double time_limit = 0.0;
  /// Box-only problems (no A_ineq, no A_eq) with positive definite Q are
  /// first tried by the primal-dual active-set method (a semismooth Newton
  /// method: each iteration guesses the active bounds from x + y / Q_ii and
  /// solves the free block by Cholesky); its result is accepted only when the
  /// KKT conditions hold, otherwise Goldfarb-Idnani takes over from its guess.
  bool box_fast_path = true;
  /// Iteration limit of that path before handing over.
  int box_fast_path_max_iterations = 30;
  /// Start from the previous solve's active set (and, for semidefinite Q,
  /// its solution as proximal centre). False: every solve starts cold.
  bool warm_start = true;
};

}  // namespace softgrasp::qp
