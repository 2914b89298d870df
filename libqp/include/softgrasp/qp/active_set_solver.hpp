#pragma once
// Dense convex QP by the Goldfarb-Idnani dual active-set method, in
// Schur-complement form, for the small QPs of the planner and the control
// loop (a few to a few hundred variables).
//
// Why dual active set: the unconstrained minimiser is dual feasible, so no
// phase-1 is needed, every iteration increases the dual objective (finite
// termination), and infeasibility shows up as a constraint that cannot be
// added (a Farkas certificate falls out). Why Schur complement: with the
// Cholesky factor L of Q fixed, adding or dropping an active constraint
// costs O(n q + q^2) (q = active count) via the Cholesky factor R of
// M = N^T Q^{-1} N, instead of O(n^2) Givens sweeps on an n x n matrix.
//
// Semidefinite Q: Goldfarb-Idnani needs Q positive definite. When Q is only
// semidefinite the solver runs proximal-point iterations
//   x_{k+1} = argmin 1/2 x^T Q x + c^T x + rho/2 ||x - x_k||^2  (constrained),
// each warm-started from the previous active set. Their fixed point solves
// the original problem; their true dual residual is rho ||x_{k+1} - x_k||.
// If the problem is unbounded, x_{k+1} - x_k converges to a recession
// direction d (Q d = 0, c^T d < 0, d in the recession cone), which is
// checked and returned as the dual-infeasibility certificate.
//
// Box-only fast path: with no general rows and positive definite Q, a
// primal-dual active-set (semismooth Newton) iteration on the free block is
// tried first (Settings::box_fast_path); its result is accepted only if the
// KKT residuals meet the tolerances, else Goldfarb-Idnani takes over from
// its last guess. That path needs no working-set factors, which is why it
// is several times faster on box-constrained problems.
//
// Accuracy: the working set's x and u are recomputed from the factors and
// polished by one step of iterative refinement before optimality is
// accepted; a constraint that is a combination of working-set normals and is
// consistent with them to tolerance is skipped rather than reported as
// infeasible (redundant equalities, duplicated rows).
//
// Real-time contract: setup() allocates everything for the dimensions;
// update_*() and solve() never allocate and never throw. Bad data is
// reported by Status::invalid_input with a message.
//
// Multiplier convention (as OSQP): for every constraint row
// l <= a^T x <= u the multiplier y is >= 0 when the upper side is active,
// <= 0 when the lower side is active, 0 when inactive, and
//   Q x + c + y_box + A_ineq^T y_ineq + A_eq^T y_eq = 0.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/qp/qp_problem.hpp"
#include "softgrasp/qp/settings.hpp"
#include "softgrasp/qp/status.hpp"

namespace softgrasp::qp {

/// Which side of a constraint row is in the active set.
enum class ActiveState : std::uint8_t { inactive, lower, upper, equal };

struct SolveResult {
  Status status = Status::invalid_input;
  int iterations = 0;            ///< Active-set changes (adds, drops, partial steps), or
                                 ///< primal-dual iterations on the box fast path.
  int proximal_iterations = 0;   ///< Outer iterations (1 when Q is positive definite).
  double primal_residual = 0.0;  ///< Max constraint violation (inf-norm).
  double dual_residual = 0.0;    ///< ||Q x + c + C^T y||_inf.
  double objective = 0.0;        ///< 1/2 x^T Q x + c^T x (NaN unless solved).
  double solve_time = 0.0;       ///< Wall time of solve(), s (includes factorising Q).
  bool regularized = false;      ///< Q was semidefinite: proximal iterations were used.
  bool box_path = false;         ///< Solved by the box-only primal-dual active-set path.
  int active_count = 0;          ///< Size of the final active set.
  /// Why: static text, or the solver's fixed message buffer (valid until the
  /// next call on the solver). Never allocated.
  std::string_view message;
};

class ActiveSetSolver {
 public:
  ActiveSetSolver() = default;
  /// Same as setup(dims, settings).
  explicit ActiveSetSolver(const QpDimensions& dims, const Settings& settings = {});
  /// setup(problem.dimensions(), settings) followed by update(problem).
  explicit ActiveSetSolver(const QpProblem& problem, const Settings& settings = {});

  /// Allocates every buffer for the dimensions. Data start as Q = 0, c = 0,
  /// infinite bounds, A = 0, b_eq = 0. Throws core::InputError if
  /// n < 1 or a count is negative. The only method that allocates.
  void setup(const QpDimensions& dims, const Settings& settings = {});

  // --- Data updates: never allocate. A wrong dimension or NaN/Inf marks the
  // data invalid (returned false); solve() then returns invalid_input with a
  // message naming the field, until valid data is given again.
  bool update(const QpProblem& problem);
  bool update_q(const Eigen::Ref<const Eigen::MatrixXd>& q);
  bool update_c(const Eigen::Ref<const Eigen::VectorXd>& c);
  bool update_bounds(const Eigen::Ref<const Eigen::VectorXd>& lower,
                     const Eigen::Ref<const Eigen::VectorXd>& upper);
  bool update_ineq(const Eigen::Ref<const Eigen::MatrixXd>& a, const Eigen::Ref<const Eigen::VectorXd>& lower,
                   const Eigen::Ref<const Eigen::VectorXd>& upper);
  bool update_ineq_bounds(const Eigen::Ref<const Eigen::VectorXd>& lower,
                          const Eigen::Ref<const Eigen::VectorXd>& upper);
  bool update_eq(const Eigen::Ref<const Eigen::MatrixXd>& a, const Eigen::Ref<const Eigen::VectorXd>& b);
  bool update_eq_rhs(const Eigen::Ref<const Eigen::VectorXd>& b);
  void update_settings(const Settings& settings) { settings_ = settings; }

  /// Solves with the current data. Never allocates, never throws.
  SolveResult solve();

  /// Forget the previous active set: the next solve starts cold.
  void reset_warm_start();
  /// Seed the next solve's working set (sizes n and m_ineq). Entries whose
  /// bound is infinite are ignored; equalities are always active. Returns
  /// false (and ignores the seed) on a size mismatch.
  bool set_warm_start(std::span<const ActiveState> box, std::span<const ActiveState> ineq);

  // --- Solution of the last solve. On primal_infeasible the y vectors hold
  // a Farkas certificate (||C^T y|| ~ 0, u^T max(y,0) + l^T min(y,0) < 0,
  // ||y||_inf = 1); on dual_infeasible x holds a direction d with Q d ~ 0,
  // c^T d < 0 inside the recession cone (||d||_inf = 1).
  [[nodiscard]] const Eigen::VectorXd& x() const { return x_; }
  [[nodiscard]] const Eigen::VectorXd& y_box() const { return y_box_; }
  [[nodiscard]] const Eigen::VectorXd& y_ineq() const { return y_ineq_; }
  [[nodiscard]] const Eigen::VectorXd& y_eq() const { return y_eq_; }
  [[nodiscard]] std::span<const ActiveState> active_box() const {
    return {state_.data(), static_cast<std::size_t>(n_)};
  }
  [[nodiscard]] std::span<const ActiveState> active_ineq() const {
    return {state_.data() + n_, static_cast<std::size_t>(mi_)};
  }
  [[nodiscard]] const SolveResult& result() const { return result_; }
  [[nodiscard]] QpDimensions dimensions() const { return {n_, mi_, me_}; }
  [[nodiscard]] const Settings& settings() const { return settings_; }

 private:
  enum class Field : std::uint8_t { q, c, bounds, ineq, eq, count };
  struct Active {
    int row;        // constraint row: [0,n) box, [n,n+mi) ineq, [n+mi, total) eq
    double sign;    // +1: normal a, rhs lower (or b_eq); -1: normal -a, rhs -upper
    bool equality;  // multiplier unrestricted, never dropped
  };

  struct Residuals {
    double primal = 0.0, dual = 0.0, primal_scale = 0.0, dual_scale = 0.0;
  };

  bool fail(Field field, const char* fmt, long long a = 0, long long b = 0);
  bool accept(Field field);
  bool check_bounds(Field field, const char* what, const Eigen::Ref<const Eigen::VectorXd>& lower,
                    const Eigen::Ref<const Eigen::VectorXd>& upper);
  SolveResult finish(Status status, const char* message, double t_start);
  bool factorize();
  [[nodiscard]] bool is_equality_row(int row) const;
  void load_normal(int row, double sign, Eigen::Ref<Eigen::VectorXd> out) const;
  void solve_q(Eigen::Ref<Eigen::VectorXd> v, int first_nonzero) const;
  [[nodiscard]] double rhs_of(const Active& a) const;
  void compute_step(double np_v, bool need_direction);
  [[nodiscard]] bool is_dependent(double np_v);
  void append_active(const Active& a, double u0);
  void drop_active(int k);
  bool try_append(int row, double sign, bool equality);
  void compute_primal(bool refine);
  [[nodiscard]] int most_negative_multiplier() const;
  void restore_dual_feasibility();
  void build_working_set();
  bool active_set_still_valid();
  Status run_dual_active_set(double t_start, int& iterations, int max_iterations);
  [[nodiscard]] int most_violated(double& sign) const;
  void compute_constraint_values();
  void extract_multipliers();
  void compute_residuals(Residuals& r);
  bool check_dual_infeasibility();
  void write_primal_certificate(double sign_p, int row_p);
  bool solve_box_pdas(double t_start, int& iterations);

  Settings settings_{};
  Eigen::Index n_ = 0, mi_ = 0, me_ = 0;
  int total_rows_ = 0;
  bool is_setup_ = false;

  // Problem data (copies).
  Eigen::MatrixXd q_;
  Eigen::VectorXd c_, lower_, upper_;
  Eigen::MatrixXd at_ineq_;  // n x mi: column j = row j of A_ineq (contiguous normals)
  Eigen::VectorXd lower_ineq_, upper_ineq_;
  Eigen::MatrixXd at_eq_;  // n x me
  Eigen::VectorXd b_eq_;
  Eigen::VectorXd row_norm_;  // per constraint row, ||a||_2 (1 for box rows)

  // Validation state: one message buffer per field so a later valid update
  // of one field does not hide another field's error.
  std::array<bool, static_cast<std::size_t>(Field::count)> field_ok_{};
  std::array<std::array<char, 160>, static_cast<std::size_t>(Field::count)> field_msg_{};
  std::array<char, 200> message_{};

  // Factorisation of G = Q (+ rho I).
  Eigen::MatrixXd l_;  // lower Cholesky factor of G
  bool factor_valid_ = false;
  bool structure_changed_ = true;  // Q or A changed since the working set was factorised
  bool q_invalid_psd_ = false;
  double rho_ = 0.0;
  double max_diag_q_ = 0.0;

  // Working set (capacity n): N (normals), B = G^{-1} N, R upper with R^T R = N^T G^{-1} N.
  std::vector<Active> active_;
  int q_count_ = 0;
  Eigen::MatrixXd n_mat_, b_mat_, r_mat_;
  Eigen::VectorXd u_, b_act_;
  double delta_ = 0.0;  // Schur pivot of the candidate constraint
  bool last_solved_ = false;

  // Iteration buffers.
  Eigen::VectorXd e_, x_, x0_, c_eff_, x_center_, d_, np_, v_, z_, w_, rho_vec_, r_vec_, tmp_q_;
  Eigen::VectorXd ax_ineq_, ax_eq_, resid_;
  std::vector<ActiveState> state_;  // per row, for output and warm start
  std::vector<ActiveState> seed_;   // warm-start seed
  bool have_seed_ = false;
  static constexpr std::uint8_t kSkipped = 2;
  std::vector<std::uint8_t> in_set_;  // per row: 1 in the working set, 2 skipped (dependent, consistent)
  int skipped_ = 0;

  // Box-only primal-dual active-set path.
  Eigen::MatrixXd qff_;                        // Q restricted to the free variables, then its Cholesky factor
  Eigen::VectorXd pd_rhs_;                     // right-hand side / solution on the free variables
  std::vector<int> free_idx_;                  // free variables of the current iterate
  std::vector<std::int8_t> pd_set_, pd_prev_;  // per variable: 0 free, -1 lower, +1 upper, 2 fixed

  // Output.
  Eigen::VectorXd y_box_, y_ineq_, y_eq_;
  SolveResult result_{};
};

}  // namespace softgrasp::qp
