#include "softgrasp/qp/active_set_solver.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "dense_linalg.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::qp {
namespace {

using Eigen::Index;

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// First non-finite entry of m, as (row, col), or (-1, -1).
std::pair<Index, Index> first_non_finite(const Eigen::Ref<const Eigen::MatrixXd>& m) {
  for (Index j = 0; j < m.cols(); ++j)
    for (Index i = 0; i < m.rows(); ++i)
      if (!std::isfinite(m(i, j))) return {i, j};
  return {-1, -1};
}

Index first_non_finite(const Eigen::Ref<const Eigen::VectorXd>& v) {
  for (Index i = 0; i < v.size(); ++i)
    if (!std::isfinite(v(i))) return i;
  return -1;
}

// Relative symmetry tolerance for Q: rounding in a product M^T M stays far below.
constexpr double kSymmetryTolerance = 1e-9;
// Relative Euclidean residual below which a constraint normal counts as a
// combination of the working-set normals (see is_dependent).
constexpr double kDependencyResidual = 1e-9;

}  // namespace

ActiveSetSolver::ActiveSetSolver(const QpDimensions& dims, const Settings& settings) {
  setup(dims, settings);
}

ActiveSetSolver::ActiveSetSolver(const QpProblem& problem, const Settings& settings) {
  setup(problem.dimensions(), settings);
  update(problem);
}

void ActiveSetSolver::setup(const QpDimensions& dims, const Settings& settings) {
  if (dims.n < 1)
    throw core::InputError("libqp::ActiveSetSolver::setup: n must be >= 1, got " + std::to_string(dims.n));
  if (dims.m_ineq < 0 || dims.m_eq < 0)
    throw core::InputError("libqp::ActiveSetSolver::setup: constraint counts must be >= 0, got m_ineq = " +
                           std::to_string(dims.m_ineq) + ", m_eq = " + std::to_string(dims.m_eq));
  settings_ = settings;
  n_ = dims.n;
  mi_ = dims.m_ineq;
  me_ = dims.m_eq;
  total_rows_ = static_cast<int>(n_ + mi_ + me_);

  q_ = Eigen::MatrixXd::Zero(n_, n_);
  c_ = Eigen::VectorXd::Zero(n_);
  lower_ = Eigen::VectorXd::Constant(n_, -kInf);
  upper_ = Eigen::VectorXd::Constant(n_, kInf);
  at_ineq_ = Eigen::MatrixXd::Zero(n_, mi_);
  lower_ineq_ = Eigen::VectorXd::Constant(mi_, -kInf);
  upper_ineq_ = Eigen::VectorXd::Constant(mi_, kInf);
  at_eq_ = Eigen::MatrixXd::Zero(n_, me_);
  b_eq_ = Eigen::VectorXd::Zero(me_);
  row_norm_ = Eigen::VectorXd::Ones(total_rows_);

  l_ = Eigen::MatrixXd::Zero(n_, n_);
  n_mat_ = Eigen::MatrixXd::Zero(n_, n_);
  b_mat_ = Eigen::MatrixXd::Zero(n_, n_);
  r_mat_ = Eigen::MatrixXd::Zero(n_, n_);
  u_ = Eigen::VectorXd::Zero(n_);
  b_act_ = Eigen::VectorXd::Zero(n_);
  active_.assign(static_cast<std::size_t>(n_), Active{0, 1.0, false});
  q_count_ = 0;

  for (Eigen::VectorXd* v : {&e_, &x_, &x0_, &c_eff_, &x_center_, &d_, &np_, &v_, &z_, &w_, &rho_vec_,
                             &r_vec_, &tmp_q_, &resid_, &y_box_})
    *v = Eigen::VectorXd::Zero(n_);
  qff_ = Eigen::MatrixXd::Zero(n_, n_);
  pd_rhs_ = Eigen::VectorXd::Zero(n_);
  free_idx_.assign(static_cast<std::size_t>(n_), 0);
  pd_set_.assign(static_cast<std::size_t>(n_), 0);
  pd_prev_.assign(static_cast<std::size_t>(n_), 0);
  ax_ineq_ = Eigen::VectorXd::Zero(mi_);
  ax_eq_ = Eigen::VectorXd::Zero(me_);
  y_ineq_ = Eigen::VectorXd::Zero(mi_);
  y_eq_ = Eigen::VectorXd::Zero(me_);
  state_.assign(static_cast<std::size_t>(total_rows_), ActiveState::inactive);
  seed_.assign(static_cast<std::size_t>(n_ + mi_), ActiveState::inactive);
  in_set_.assign(static_cast<std::size_t>(total_rows_), 0);
  have_seed_ = false;
  last_solved_ = false;

  field_ok_.fill(true);
  for (auto& m : field_msg_) m[0] = '\0';
  factor_valid_ = false;
  structure_changed_ = true;
  is_setup_ = true;
  result_ = SolveResult{};
  result_.message = "not solved yet";
}

// ---------------------------------------------------------------- updates

bool ActiveSetSolver::fail(Field field, const char* fmt, long long a, long long b) {
  auto& buf = field_msg_[static_cast<std::size_t>(field)];
  std::snprintf(buf.data(), buf.size(), fmt, a, b);
  field_ok_[static_cast<std::size_t>(field)] = false;
  return false;
}

bool ActiveSetSolver::accept(Field field) {
  field_ok_[static_cast<std::size_t>(field)] = true;
  return true;
}

bool ActiveSetSolver::check_bounds(Field field, const char* what,
                                   const Eigen::Ref<const Eigen::VectorXd>& lower,
                                   const Eigen::Ref<const Eigen::VectorXd>& upper) {
  for (Index i = 0; i < lower.size(); ++i) {
    const double l = lower(i), u = upper(i);
    if (std::isnan(l) || std::isnan(u)) {
      auto& buf = field_msg_[static_cast<std::size_t>(field)];
      std::snprintf(buf.data(), buf.size(), "%s bound %lld is NaN", what, static_cast<long long>(i));
      field_ok_[static_cast<std::size_t>(field)] = false;
      return false;
    }
    if (l == kInf || u == -kInf || l > u) {
      auto& buf = field_msg_[static_cast<std::size_t>(field)];
      std::snprintf(buf.data(), buf.size(), "%s bounds of row %lld are empty (lower %g, upper %g)", what,
                    static_cast<long long>(i), l, u);
      field_ok_[static_cast<std::size_t>(field)] = false;
      return false;
    }
  }
  return true;
}

bool ActiveSetSolver::update(const QpProblem& p) {
  bool ok = update_q(p.q);
  ok = update_c(p.c) && ok;
  ok = update_bounds(p.lower, p.upper) && ok;
  ok = update_ineq(p.a_ineq, p.lower_ineq, p.upper_ineq) && ok;
  ok = update_eq(p.a_eq, p.b_eq) && ok;
  return ok;
}

bool ActiveSetSolver::update_q(const Eigen::Ref<const Eigen::MatrixXd>& q) {
  if (!is_setup_) return false;
  if (q.rows() != n_ || q.cols() != n_)
    return fail(Field::q, "Q must be n x n = %lld x %lld", static_cast<long long>(n_),
                static_cast<long long>(n_));
  // One pass over the lower triangle: finiteness and symmetry, the latter
  // relative to sqrt(|Q_ii Q_jj|) (which bounds |Q_ij| for a PSD matrix).
  for (Index j = 0; j < n_; ++j) {
    const double djj = std::abs(q(j, j));
    if (!std::isfinite(q(j, j))) return fail(Field::q, "Q(%lld, %lld) is not finite", j, j);
    for (Index i = j + 1; i < n_; ++i) {
      const double a = q(i, j), b = q(j, i);
      if (!std::isfinite(a)) return fail(Field::q, "Q(%lld, %lld) is not finite", i, j);
      if (!std::isfinite(b)) return fail(Field::q, "Q(%lld, %lld) is not finite", j, i);
      if (std::abs(a - b) >
          kSymmetryTolerance * (std::sqrt(djj * std::abs(q(i, i))) + std::abs(a) + std::abs(b)))
        return fail(Field::q, "Q is not symmetric: Q(%lld, %lld) != Q(j, i)", i, j);
    }
  }
  q_ = q;
  factor_valid_ = false;
  structure_changed_ = true;
  return accept(Field::q);
}

bool ActiveSetSolver::update_c(const Eigen::Ref<const Eigen::VectorXd>& c) {
  if (!is_setup_) return false;
  if (c.size() != n_) return fail(Field::c, "c must have n = %lld entries (got %lld)", n_, c.size());
  if (const Index i = first_non_finite(c); i >= 0) return fail(Field::c, "c(%lld) is not finite", i);
  c_ = c;
  return accept(Field::c);
}

bool ActiveSetSolver::update_bounds(const Eigen::Ref<const Eigen::VectorXd>& lower,
                                    const Eigen::Ref<const Eigen::VectorXd>& upper) {
  if (!is_setup_) return false;
  if (lower.size() != n_ || upper.size() != n_)
    return fail(Field::bounds, "box bounds must have n = %lld entries (got %lld)", n_,
                lower.size() != n_ ? lower.size() : upper.size());
  if (!check_bounds(Field::bounds, "box", lower, upper)) return false;
  lower_ = lower;
  upper_ = upper;
  return accept(Field::bounds);
}

bool ActiveSetSolver::update_ineq(const Eigen::Ref<const Eigen::MatrixXd>& a,
                                  const Eigen::Ref<const Eigen::VectorXd>& lower,
                                  const Eigen::Ref<const Eigen::VectorXd>& upper) {
  if (!is_setup_) return false;
  if (a.rows() != mi_ || a.cols() != n_)
    return fail(Field::ineq, "A_ineq must be m_ineq x n = %lld x %lld", mi_, n_);
  if (auto [i, j] = first_non_finite(a); i >= 0)
    return fail(Field::ineq, "A_ineq(%lld, %lld) is not finite", i, j);
  if (!update_ineq_bounds(lower, upper)) return false;
  at_ineq_ = a.transpose();
  for (Index j = 0; j < mi_; ++j) row_norm_(n_ + j) = at_ineq_.col(j).norm();
  structure_changed_ = true;
  return accept(Field::ineq);
}

bool ActiveSetSolver::update_ineq_bounds(const Eigen::Ref<const Eigen::VectorXd>& lower,
                                         const Eigen::Ref<const Eigen::VectorXd>& upper) {
  if (!is_setup_) return false;
  if (lower.size() != mi_ || upper.size() != mi_)
    return fail(Field::ineq, "inequality bounds must have m_ineq = %lld entries (got %lld)", mi_,
                lower.size() != mi_ ? lower.size() : upper.size());
  if (!check_bounds(Field::ineq, "inequality", lower, upper)) return false;
  lower_ineq_ = lower;
  upper_ineq_ = upper;
  return accept(Field::ineq);
}

bool ActiveSetSolver::update_eq(const Eigen::Ref<const Eigen::MatrixXd>& a,
                                const Eigen::Ref<const Eigen::VectorXd>& b) {
  if (!is_setup_) return false;
  if (a.rows() != me_ || a.cols() != n_)
    return fail(Field::eq, "A_eq must be m_eq x n = %lld x %lld", me_, n_);
  if (auto [i, j] = first_non_finite(a); i >= 0)
    return fail(Field::eq, "A_eq(%lld, %lld) is not finite", i, j);
  if (!update_eq_rhs(b)) return false;
  at_eq_ = a.transpose();
  for (Index j = 0; j < me_; ++j) row_norm_(n_ + mi_ + j) = at_eq_.col(j).norm();
  structure_changed_ = true;
  return accept(Field::eq);
}

bool ActiveSetSolver::update_eq_rhs(const Eigen::Ref<const Eigen::VectorXd>& b) {
  if (!is_setup_) return false;
  if (b.size() != me_) return fail(Field::eq, "b_eq must have m_eq = %lld entries (got %lld)", me_, b.size());
  if (const Index i = first_non_finite(b); i >= 0) return fail(Field::eq, "b_eq(%lld) is not finite", i);
  b_eq_ = b;
  return accept(Field::eq);
}

void ActiveSetSolver::reset_warm_start() {
  have_seed_ = false;
  last_solved_ = false;
  structure_changed_ = true;
  std::fill(state_.begin(), state_.end(), ActiveState::inactive);
}

bool ActiveSetSolver::set_warm_start(std::span<const ActiveState> box, std::span<const ActiveState> ineq) {
  if (!is_setup_ || box.size() != static_cast<std::size_t>(n_) ||
      ineq.size() != static_cast<std::size_t>(mi_))
    return false;
  std::copy(box.begin(), box.end(), seed_.begin());
  std::copy(ineq.begin(), ineq.end(), seed_.begin() + n_);
  have_seed_ = true;
  structure_changed_ = true;
  return true;
}

// ------------------------------------------------------------ constraints

bool ActiveSetSolver::is_equality_row(int row) const {
  if (row >= n_ + mi_) return true;
  if (row < n_) return lower_(row) == upper_(row);
  return lower_ineq_(row - n_) == upper_ineq_(row - n_);
}

void ActiveSetSolver::load_normal(int row, double sign, Eigen::Ref<Eigen::VectorXd> out) const {
  if (row < n_) {
    out.setZero();
    out(row) = sign;
  } else if (row < n_ + mi_) {
    out = sign * at_ineq_.col(row - n_);
  } else {
    out = sign * at_eq_.col(row - n_ - mi_);
  }
}

double ActiveSetSolver::rhs_of(const Active& a) const {
  const int row = a.row;
  if (row < n_) return a.sign > 0 ? lower_(row) : -upper_(row);
  if (row < n_ + mi_) return a.sign > 0 ? lower_ineq_(row - n_) : -upper_ineq_(row - n_);
  return a.sign * b_eq_(row - n_ - mi_);
}

// v <- G^{-1} v, where v(0 .. first_nonzero-1) == 0 lets the forward
// substitution start late (box normals are unit vectors).
void ActiveSetSolver::solve_q(Eigen::Ref<Eigen::VectorXd> v, int first_nonzero) const {
  const Index t = n_ - first_nonzero;
  l_.bottomRightCorner(t, t).triangularView<Eigen::Lower>().solveInPlace(v.tail(t));
  l_.triangularView<Eigen::Lower>().transpose().solveInPlace(v);
}

// ---------------------------------------------------------- factorisation

bool ActiveSetSolver::factorize() {
  max_diag_q_ = q_.diagonal().maxCoeff();
  if (const Index i =
          [&] {
            for (Index k = 0; k < n_; ++k)
              if (q_(k, k) < 0.0) return k;
            return Index{-1};
          }();
      i >= 0) {
    std::snprintf(message_.data(), message_.size(), "Q is not positive semidefinite: Q(%lld, %lld) = %g < 0",
                  static_cast<long long>(i), static_cast<long long>(i), q_(i, i));
    return false;
  }
  l_ = q_;
  bool pd = detail::cholesky_lower_in_place(l_) < 0;
  if (pd) {
    const double min_pivot = l_.diagonal().minCoeff();
    pd = min_pivot * min_pivot >= settings_.pd_pivot_ratio * max_diag_q_;
  }
  if (pd) {
    rho_ = 0.0;
  } else {
    rho_ = settings_.psd_regularization * (max_diag_q_ > 0.0 ? max_diag_q_ : 1.0);
    l_ = q_;
    l_.diagonal().array() += rho_;
    if (const Index col = detail::cholesky_lower_in_place(l_); col >= 0) {
      std::snprintf(message_.data(), message_.size(),
                    "Q is not positive semidefinite: Cholesky of Q + %g I fails at column %lld", rho_,
                    static_cast<long long>(col));
      return false;
    }
  }
  factor_valid_ = true;
  structure_changed_ = true;
  return true;
}

// ----------------------------------------------------------- working set

// For the constraint whose normal is np_ and v_ = G^{-1} np_: w = N^T v,
// rho = R^{-T} w, r = R^{-1} rho = M^{-1} N^T G^{-1} np, z = v - B r
// (the primal step direction), delta = np^T z (the new Schur pivot).
void ActiveSetSolver::compute_step(double np_v, bool need_direction) {
  const int q = q_count_;
  if (q == 0) {
    delta_ = np_v;
    if (need_direction) z_ = v_;
    return;
  }
  auto r = r_mat_.topLeftCorner(q, q).triangularView<Eigen::Upper>();
  rho_vec_.head(q).noalias() = n_mat_.leftCols(q).transpose() * v_;
  r.transpose().solveInPlace(rho_vec_.head(q));
  delta_ = np_v - rho_vec_.head(q).squaredNorm();
  if (!need_direction) return;
  r_vec_.head(q) = rho_vec_.head(q);
  r.solveInPlace(r_vec_.head(q));
  z_ = v_;
  z_.noalias() -= b_mat_.leftCols(q) * r_vec_.head(q);
}

// The candidate normal np lies in the span of the working-set normals.
// The Schur pivot delta = np^T G^{-1} np - ||rho||^2 alone is not enough:
// when Q is semidefinite, G^{-1} = (Q + rho I)^{-1} inflates null-space
// components by 1/rho and makes delta / np^T G^{-1} np tiny for clearly
// independent normals. So a small pivot is confirmed in the Euclidean norm:
// ||np - N r||_inf <= kDependencyResidual ||np||_inf (needs r, i.e.
// compute_step(np_v, true)).
bool ActiveSetSolver::is_dependent(double np_v) {
  // A full working set (q = n) spans R^n: any further normal is dependent.
  if (q_count_ >= n_ || !(np_v > 0.0) || !(delta_ > 0.0)) return true;
  if (delta_ > settings_.dependency_tolerance * np_v) return false;
  const int q = q_count_;
  e_ = np_;
  if (q > 0) e_.noalias() -= n_mat_.leftCols(q) * r_vec_.head(q);
  return e_.lpNorm<Eigen::Infinity>() <= kDependencyResidual * np_.lpNorm<Eigen::Infinity>();
}

void ActiveSetSolver::append_active(const Active& a, double u0) {
  const int q = q_count_;
  n_mat_.col(q) = np_;
  b_mat_.col(q) = v_;
  if (q > 0) r_mat_.col(q).head(q) = rho_vec_.head(q);
  r_mat_(q, q) = std::sqrt(delta_);
  u_(q) = u0;
  active_[static_cast<std::size_t>(q)] = a;
  in_set_[static_cast<std::size_t>(a.row)] = 1;
  ++q_count_;
}

// Removes working-set entry k; the Cholesky factor R of N^T G^{-1} N loses
// column k and is re-triangularised by Givens rotations (O(q^2)).
void ActiveSetSolver::drop_active(int k) {
  const int q = q_count_;
  in_set_[static_cast<std::size_t>(active_[static_cast<std::size_t>(k)].row)] = 0;
  if (skipped_ > 0) {  // rows skipped as dependent may not be dependent on the smaller set
    for (auto& f : in_set_)
      if (f == kSkipped) f = 0;
    skipped_ = 0;
  }
  for (int j = k; j < q - 1; ++j) {
    n_mat_.col(j) = n_mat_.col(j + 1);
    b_mat_.col(j) = b_mat_.col(j + 1);
    r_mat_.col(j).head(j + 2) = r_mat_.col(j + 1).head(j + 2);
    u_(j) = u_(j + 1);
    active_[static_cast<std::size_t>(j)] = active_[static_cast<std::size_t>(j + 1)];
  }
  for (int j = k; j < q - 1; ++j) {
    const double a = r_mat_(j, j), b = r_mat_(j + 1, j);
    const double h = std::hypot(a, b);
    const double c = a / h, s = b / h;
    r_mat_(j, j) = h;
    r_mat_(j + 1, j) = 0.0;
    for (int l = j + 1; l < q - 1; ++l) {
      const double t1 = r_mat_(j, l), t2 = r_mat_(j + 1, l);
      r_mat_(j, l) = c * t1 + s * t2;
      r_mat_(j + 1, l) = -s * t1 + c * t2;
    }
  }
  --q_count_;
}

// Tries to add a row to the working set without a step (warm start and
// equalities); linearly dependent rows are skipped.
bool ActiveSetSolver::try_append(int row, double sign, bool equality) {
  if (q_count_ >= n_) return false;
  load_normal(row, sign, np_);
  v_ = np_;
  solve_q(v_, row < n_ ? row : 0);
  const double np_v = np_.dot(v_);
  compute_step(np_v, true);
  if (is_dependent(np_v) || !(delta_ > 0.0)) return false;
  append_active(Active{row, sign, equality}, 0.0);
  return true;
}

bool ActiveSetSolver::active_set_still_valid() {
  for (int j = 0; j < q_count_; ++j) {
    Active& a = active_[static_cast<std::size_t>(j)];
    if (a.row >= n_ + mi_) continue;
    const double bound = a.row < n_ ? (a.sign > 0 ? lower_(a.row) : upper_(a.row))
                                    : (a.sign > 0 ? lower_ineq_(a.row - n_) : upper_ineq_(a.row - n_));
    if (!std::isfinite(bound)) return false;
    a.equality = is_equality_row(a.row);
  }
  return true;
}

void ActiveSetSolver::build_working_set() {
  q_count_ = 0;
  skipped_ = 0;
  std::fill(in_set_.begin(), in_set_.end(), std::uint8_t{0});
  for (int row = static_cast<int>(n_ + mi_); row < total_rows_; ++row) try_append(row, 1.0, true);
  for (int row = 0; row < n_ + mi_; ++row)
    if (is_equality_row(row)) try_append(row, 1.0, true);
  const ActiveState* seed = nullptr;
  if (have_seed_)
    seed = seed_.data();
  else if (settings_.warm_start && last_solved_)
    seed = state_.data();
  if (seed != nullptr) {
    for (int row = 0; row < n_ + mi_; ++row) {
      const ActiveState s = seed[row];
      if (s == ActiveState::inactive || in_set_[static_cast<std::size_t>(row)] || is_equality_row(row))
        continue;
      const double lo = row < n_ ? lower_(row) : lower_ineq_(row - n_);
      const double hi = row < n_ ? upper_(row) : upper_ineq_(row - n_);
      if (s == ActiveState::lower && std::isfinite(lo))
        try_append(row, 1.0, false);
      else if (s == ActiveState::upper && std::isfinite(hi))
        try_append(row, -1.0, false);
    }
  }
  have_seed_ = false;
  structure_changed_ = false;
}

// x, u of the equality-constrained problem on the working set:
// M u = b_A - N^T x0, x = x0 + B u. With refine, one step of iterative
// refinement on the KKT residuals follows: when Q is (nearly) semidefinite,
// x0 = -G^{-1} c is large and x = x0 + B u cancels, and the step recovers the
// digits that cancellation lost.
void ActiveSetSolver::compute_primal(bool refine) {
  const int q = q_count_;
  x_ = x0_;
  auto t = tmp_q_.head(q);
  auto r = r_mat_.topLeftCorner(q, q).triangularView<Eigen::Upper>();
  if (q > 0) {
    for (int j = 0; j < q; ++j) b_act_(j) = rhs_of(active_[static_cast<std::size_t>(j)]);
    t = b_act_.head(q);
    t.noalias() -= n_mat_.leftCols(q).transpose() * x0_;
    r.transpose().solveInPlace(t);
    r.solveInPlace(t);
    u_.head(q) = t;
    x_.noalias() += b_mat_.leftCols(q) * u_.head(q);
  }
  if (!refine) return;
  // e = -c_eff - (G x - N u); dx0 = G^{-1} e; M du = (b_A - N^T x) - N^T dx0.
  e_ = -c_eff_;
  e_.noalias() -= q_ * x_;
  if (rho_ > 0.0) e_ -= rho_ * x_;
  if (q > 0) e_.noalias() += n_mat_.leftCols(q) * u_.head(q);
  solve_q(e_, 0);
  x_ += e_;
  if (q > 0) {
    t = b_act_.head(q);
    t.noalias() -= n_mat_.leftCols(q).transpose() * x_;
    r.transpose().solveInPlace(t);
    r.solveInPlace(t);
    u_.head(q) += t;
    x_.noalias() += b_mat_.leftCols(q) * t;
  }
}

// Index of the most negative inequality multiplier below -tol, or -1.
int ActiveSetSolver::most_negative_multiplier() const {
  const int q = q_count_;
  const double tol = settings_.eps_abs * (1.0 + (q > 0 ? u_.head(q).cwiseAbs().maxCoeff() : 0.0));
  int worst = -1;
  double worst_u = -tol;
  for (int j = 0; j < q; ++j)
    if (!active_[static_cast<std::size_t>(j)].equality && u_(j) < worst_u) {
      worst_u = u_(j);
      worst = j;
    }
  return worst;
}

// Dual feasibility of the working set: drop the most negative inequality
// multiplier until none is left (the warm-start entry point of the method).
void ActiveSetSolver::restore_dual_feasibility() {
  for (;;) {
    compute_primal(false);
    const int worst = most_negative_multiplier();
    if (worst < 0) return;
    drop_active(worst);
  }
}

void ActiveSetSolver::compute_constraint_values() {
  if (mi_ > 0) ax_ineq_.noalias() = at_ineq_.transpose() * x_;
  if (me_ > 0) ax_eq_.noalias() = at_eq_.transpose() * x_;
}

// The most violated constraint outside the working set, measured as distance
// (violation / ||a||); rows violated by less than eps_abs + eps_rel * |value|
// count as satisfied. Returns -1 if none.
int ActiveSetSolver::most_violated(double& sign) const {
  const double ea = settings_.eps_abs, er = settings_.eps_rel;
  int best = -1;
  double best_dist = 0.0;
  auto consider = [&](int row, double value, double lo, double hi, double norm) {
    if (in_set_[static_cast<std::size_t>(row)]) return;
    const double d_lo = lo - value, d_hi = value - hi;
    if (d_lo > ea + er * std::max(std::abs(lo), std::abs(value))) {
      const double dist = d_lo / norm;
      if (dist > best_dist) {
        best_dist = dist;
        best = row;
        sign = 1.0;
      }
    } else if (d_hi > ea + er * std::max(std::abs(hi), std::abs(value))) {
      const double dist = d_hi / norm;
      if (dist > best_dist) {
        best_dist = dist;
        best = row;
        sign = -1.0;
      }
    }
  };
  for (int i = 0; i < n_; ++i) consider(i, x_(i), lower_(i), upper_(i), 1.0);
  for (int j = 0; j < mi_; ++j) {
    const int row = static_cast<int>(n_ + j);
    consider(row, ax_ineq_(j), lower_ineq_(j), upper_ineq_(j), std::max(row_norm_(row), 1e-300));
  }
  for (int j = 0; j < me_; ++j) {
    const int row = static_cast<int>(n_ + mi_ + j);
    consider(row, ax_eq_(j), b_eq_(j), b_eq_(j), std::max(row_norm_(row), 1e-300));
  }
  return best;
}

// Farkas certificate when row p (with the given side) cannot be added: its
// signed normal equals N r with r <= 0 on inequalities, so the combination
// lambda = (1 on p, -r on the working set) of signed normals vanishes while
// lambda^T b > lambda^T (signed normals)^T x for every x.
void ActiveSetSolver::write_primal_certificate(double sign_p, int row_p) {
  y_box_.setZero();
  y_ineq_.setZero();
  y_eq_.setZero();
  auto set_y = [&](int row, double value) {
    if (row < n_)
      y_box_(row) += value;
    else if (row < n_ + mi_)
      y_ineq_(row - n_) += value;
    else
      y_eq_(row - n_ - mi_) += value;
  };
  set_y(row_p, -sign_p);
  for (int j = 0; j < q_count_; ++j) {
    const Active& a = active_[static_cast<std::size_t>(j)];
    // lambda_j = -r_j must be >= 0 on inequalities; r_j in (0, r_tol] is rounding.
    const double lambda = a.equality ? -r_vec_(j) : std::max(-r_vec_(j), 0.0);
    set_y(a.row, -a.sign * lambda);
  }
  const double scale = std::max({y_box_.cwiseAbs().maxCoeff(), mi_ > 0 ? y_ineq_.cwiseAbs().maxCoeff() : 0.0,
                                 me_ > 0 ? y_eq_.cwiseAbs().maxCoeff() : 0.0});
  if (scale > 0.0) {
    y_box_ /= scale;
    y_ineq_ /= scale;
    y_eq_ /= scale;
  }
}

// Goldfarb-Idnani main loop from the current working set and x0 = -G^{-1} c_eff.
Status ActiveSetSolver::run_dual_active_set(double t_start, int& iterations, int max_iterations) {
  restore_dual_feasibility();
  bool refined = false;
  for (;;) {
    compute_constraint_values();
    double sign = 1.0;
    const int p = most_violated(sign);
    if (p < 0) {
      // Optimal for the working set; accept only after iterative refinement
      // has confirmed that no constraint is violated.
      if (refined) return Status::solved;
      compute_primal(true);
      refined = true;
      if (const int worst = most_negative_multiplier(); worst >= 0) {
        drop_active(worst);
        restore_dual_feasibility();
        refined = false;
      }
      continue;
    }
    refined = false;
    load_normal(p, sign, np_);
    v_ = np_;
    solve_q(v_, p < n_ ? p : 0);
    const double np_v = np_.dot(v_);
    const Active cand{p, sign, is_equality_row(p)};
    const double b_p = rhs_of(cand);
    double u_p = 0.0;
    for (;;) {
      if (++iterations > max_iterations) return Status::max_iterations;
      if (settings_.time_limit > 0.0 && now_seconds() - t_start > settings_.time_limit)
        return Status::time_limit;
      compute_step(np_v, true);
      const int q = q_count_;
      const bool dependent = is_dependent(np_v);
      if (dependent) {
        // np = N r: at a point where the working set is tight, the violation
        // of p is exactly b_p - r^T b_A, free of the rounding in x. Within
        // tolerance, p is consistent with the working set: skip it.
        double implied = 0.0, implied_scale = 0.0;
        for (int j = 0; j < q; ++j) {
          const double term = r_vec_(j) * rhs_of(active_[static_cast<std::size_t>(j)]);
          implied += term;
          implied_scale = std::max(implied_scale, std::abs(term));
        }
        const double gap = b_p - implied;
        if (gap <= settings_.eps_abs + settings_.eps_rel * std::max(std::abs(b_p), implied_scale)) {
          in_set_[static_cast<std::size_t>(p)] = kSkipped;
          ++skipped_;
          if (u_p > 0.0) restore_dual_feasibility();  // undo the partial steps taken for p
          break;
        }
      }
      // Dual step limit: an inequality multiplier reaching zero.
      double t1 = kInf;
      int k = -1;
      const double r_tol = 1e-14 * (q > 0 ? r_vec_.head(q).cwiseAbs().maxCoeff() : 0.0);
      for (int j = 0; j < q; ++j) {
        if (active_[static_cast<std::size_t>(j)].equality || !(r_vec_(j) > r_tol)) continue;
        const double ratio = std::max(u_(j), 0.0) / r_vec_(j);
        if (ratio < t1) {
          t1 = ratio;
          k = j;
        }
      }
      const double s_p = np_.dot(x_) - b_p;  // < 0 while p is violated
      const double t2 = dependent ? kInf : std::max(-s_p, 0.0) / delta_;
      const double t = std::min(t1, t2);
      if (t == kInf) {
        write_primal_certificate(sign, p);
        return Status::primal_infeasible;
      }
      if (q > 0) u_.head(q).noalias() -= t * r_vec_.head(q);
      u_p += t;
      if (!dependent) x_.noalias() += t * z_;
      if (!dependent && t2 <= t1) {
        if (!(delta_ > 0.0)) return Status::numerical_error;  // cannot happen unless G^{-1} lost definiteness
        append_active(cand, u_p);
        // x and u were updated by the step itself; recompute them from the
        // factors only if rounding made a multiplier negative.
        if (most_negative_multiplier() >= 0) restore_dual_feasibility();
        break;
      }
      drop_active(k);
    }
  }
}

void ActiveSetSolver::extract_multipliers() {
  y_box_.setZero();
  y_ineq_.setZero();
  y_eq_.setZero();
  for (int j = 0; j < q_count_; ++j) {
    const Active& a = active_[static_cast<std::size_t>(j)];
    const double y = -a.sign * u_(j);
    if (a.row < n_)
      y_box_(a.row) = y;
    else if (a.row < n_ + mi_)
      y_ineq_(a.row - n_) = y;
    else
      y_eq_(a.row - n_ - mi_) = y;
  }
}

void ActiveSetSolver::compute_residuals(Residuals& r) {
  compute_constraint_values();
  double primal = 0.0;
  for (Index i = 0; i < n_; ++i) primal = std::max({primal, lower_(i) - x_(i), x_(i) - upper_(i)});
  for (Index j = 0; j < mi_; ++j)
    primal = std::max({primal, lower_ineq_(j) - ax_ineq_(j), ax_ineq_(j) - upper_ineq_(j)});
  for (Index j = 0; j < me_; ++j) primal = std::max(primal, std::abs(ax_eq_(j) - b_eq_(j)));
  r.primal = primal;
  r.primal_scale = std::max({x_.lpNorm<Eigen::Infinity>(), mi_ > 0 ? ax_ineq_.lpNorm<Eigen::Infinity>() : 0.0,
                             me_ > 0 ? ax_eq_.lpNorm<Eigen::Infinity>() : 0.0,
                             me_ > 0 ? b_eq_.lpNorm<Eigen::Infinity>() : 0.0});
  resid_.noalias() = q_ * x_;
  const double qx = resid_.lpNorm<Eigen::Infinity>();
  d_ = y_box_;
  if (mi_ > 0) d_.noalias() += at_ineq_ * y_ineq_;
  if (me_ > 0) d_.noalias() += at_eq_ * y_eq_;
  const double cty = d_.lpNorm<Eigen::Infinity>();
  resid_ += c_;
  resid_ += d_;
  r.dual = resid_.lpNorm<Eigen::Infinity>();
  r.dual_scale = std::max({qx, cty, c_.lpNorm<Eigen::Infinity>()});
}

// d = x_{k+1} - x_k of the proximal iterations: a certificate of
// unboundedness if Q d ~ 0, c^T d < 0 and d lies in the recession cone.
bool ActiveSetSolver::check_dual_infeasibility() {
  const double dn = d_.lpNorm<Eigen::Infinity>();
  if (!(dn > 0.0)) return false;
  const double tol = settings_.eps_dual_infeasible * dn;
  resid_.noalias() = q_ * d_;
  if (resid_.lpNorm<Eigen::Infinity>() > tol * std::max(max_diag_q_, 1e-300)) return false;
  if (!(c_.dot(d_) < -tol * c_.lpNorm<Eigen::Infinity>())) return false;
  for (Index i = 0; i < n_; ++i) {
    if (std::isfinite(upper_(i)) && d_(i) > tol) return false;
    if (std::isfinite(lower_(i)) && d_(i) < -tol) return false;
  }
  for (Index j = 0; j < mi_; ++j) {
    const double ad = at_ineq_.col(j).dot(d_), t = tol * row_norm_(n_ + j);
    if (std::isfinite(upper_ineq_(j)) && ad > t) return false;
    if (std::isfinite(lower_ineq_(j)) && ad < -t) return false;
  }
  for (Index j = 0; j < me_; ++j)
    if (std::abs(at_eq_.col(j).dot(d_)) > tol * row_norm_(n_ + mi_ + j)) return false;
  return true;
}

SolveResult ActiveSetSolver::finish(Status status, const char* message, double t_start) {
  result_.status = status;
  result_.message = message;
  result_.solve_time = now_seconds() - t_start;
  return result_;
}

// ------------------------------------------------------ box-only fast path

// Primal-dual active set (Hintermueller, Ito & Kunisch 2003) for
// min 1/2 x^T Q x + c^T x on l <= x <= u. With y = -(Q x + c) on the active
// bounds: a bound is guessed active when y_i + Q_ii (x_i - bound_i) has the
// sign of an active multiplier; the free block is then solved exactly. It
// converges in a few iterations on typical problems but is not globally
// convergent for every positive definite Q, so the result is accepted only
// after the KKT conditions are checked; otherwise the caller falls back to
// Goldfarb-Idnani, seeded with the last guess. Cost per iteration:
// Cholesky of the free block plus two matrix-vector products with Q.
bool ActiveSetSolver::solve_box_pdas(double t_start, int& iterations) {
  const Eigen::Index n = n_;
  const double ea = settings_.eps_abs, er = settings_.eps_rel;
  // Start: the previous solution (warm), or the unconstrained minimiser
  // -Q^{-1} c with y = 0 (cold; the factor of Q exists already), so the first
  // guess is "the bounds the unconstrained minimiser violates".
  if (!(settings_.warm_start && last_solved_)) {
    x_ = -c_;
    solve_q(x_, 0);
    y_box_.setZero();
  }
  std::fill(pd_prev_.begin(), pd_prev_.end(), std::int8_t{99});
  for (int it = 0; it < settings_.box_fast_path_max_iterations; ++it) {
    if (settings_.time_limit > 0.0 && now_seconds() - t_start > settings_.time_limit) return false;
    ++iterations;
    // Guess the active set.
    int nf = 0;
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double lo = lower_(i), hi = upper_(i);
      const double gamma = q_(i, i) > 0.0 ? q_(i, i) : 1.0;
      // Ties (x on the bound to tolerance with y ~ 0, i.e. degenerate bounds)
      // count as active: deciding them by rounding makes the guess flip
      // between iterations and never settle.
      std::int8_t s = 0;
      if (lo == hi)
        s = 2;
      else if (hi < kInf && y_box_(i) + gamma * (x_(i) - hi) > -gamma * (ea + er * std::abs(hi)))
        s = 1;
      else if (lo > -kInf && y_box_(i) + gamma * (x_(i) - lo) < gamma * (ea + er * std::abs(lo)))
        s = -1;
      pd_set_[static_cast<std::size_t>(i)] = s;
      changed = changed || s != pd_prev_[static_cast<std::size_t>(i)];
      if (s == 0)
        free_idx_[static_cast<std::size_t>(nf++)] = static_cast<int>(i);
      else
        x_(i) = s == 1 ? hi : lo;
    }
    if (!changed && it > 0) {
      // Fixed point of the guess: accept if x is feasible and y has the right signs.
      bool ok = true;
      for (Eigen::Index i = 0; i < n && ok; ++i) {
        const std::int8_t s = pd_set_[static_cast<std::size_t>(i)];
        const double tol_y = ea + er * std::abs(c_(i));
        if (s == 0)
          ok = x_(i) >= lower_(i) - (ea + er * std::abs(lower_(i))) &&
               x_(i) <= upper_(i) + (ea + er * std::abs(upper_(i)));
        else if (s == 1)
          ok = y_box_(i) >= -tol_y;
        else if (s == -1)
          ok = y_box_(i) <= tol_y;
      }
      if (!ok) return false;
      std::fill(state_.begin(), state_.end(), ActiveState::inactive);
      q_count_ = 0;
      for (Eigen::Index i = 0; i < n; ++i) {
        const std::int8_t s = pd_set_[static_cast<std::size_t>(i)];
        state_[static_cast<std::size_t>(i)] = s == 0    ? ActiveState::inactive
                                              : s == 1  ? ActiveState::upper
                                              : s == -1 ? ActiveState::lower
                                                        : ActiveState::equal;
        q_count_ += s != 0;
      }
      return true;
    }
    std::copy(pd_set_.begin(), pd_set_.end(), pd_prev_.begin());
    // Free block: Q_FF x_F = -(c + Q x_A)_F.
    for (int a = 0; a < nf; ++a) x_(free_idx_[static_cast<std::size_t>(a)]) = 0.0;
    resid_.noalias() = q_ * x_;
    if (nf > 0) {
      auto qff = qff_.topLeftCorner(nf, nf);
      for (int b = 0; b < nf; ++b) {
        const Eigen::Index jb = free_idx_[static_cast<std::size_t>(b)];
        for (int a = b; a < nf; ++a) qff(a, b) = q_(free_idx_[static_cast<std::size_t>(a)], jb);
      }
      if (detail::cholesky_lower_in_place(qff) >= 0) return false;
      auto rhs = pd_rhs_.head(nf);
      for (int a = 0; a < nf; ++a) {
        const Eigen::Index i = free_idx_[static_cast<std::size_t>(a)];
        rhs(a) = -(c_(i) + resid_(i));
      }
      qff.triangularView<Eigen::Lower>().solveInPlace(rhs);
      qff.triangularView<Eigen::Lower>().transpose().solveInPlace(rhs);
      for (int a = 0; a < nf; ++a) x_(free_idx_[static_cast<std::size_t>(a)]) = rhs(a);
      resid_.noalias() = q_ * x_;
    }
    y_box_ = -(resid_ + c_);
    for (int a = 0; a < nf; ++a) y_box_(free_idx_[static_cast<std::size_t>(a)]) = 0.0;
  }
  return false;
}

// ------------------------------------------------------------------ solve

SolveResult ActiveSetSolver::solve() {
  const double t_start = now_seconds();
  result_ = SolveResult{};
  result_.objective = std::numeric_limits<double>::quiet_NaN();
  if (!is_setup_) return finish(Status::invalid_input, "solver is not set up (call setup first)", t_start);
  for (std::size_t f = 0; f < field_ok_.size(); ++f)
    if (!field_ok_[f]) {
      last_solved_ = false;
      return finish(Status::invalid_input, field_msg_[f].data(), t_start);
    }
  if (!factor_valid_ && !factorize()) {
    last_solved_ = false;
    return finish(Status::invalid_input, message_.data(), t_start);
  }
  result_.regularized = rho_ > 0.0;
  const int max_iterations = settings_.max_iterations > 0 ? settings_.max_iterations : 20 * total_rows_ + 100;

  if (!settings_.warm_start) {
    last_solved_ = false;
    have_seed_ = false;
  }
  int iterations = 0;
  if (settings_.box_fast_path && mi_ == 0 && me_ == 0 && rho_ == 0.0 && !have_seed_) {
    if (solve_box_pdas(t_start, iterations)) {
      y_ineq_.setZero();
      y_eq_.setZero();
      Residuals res{};
      compute_residuals(res);
      const bool strict = res.primal <= settings_.eps_abs + settings_.eps_rel * res.primal_scale &&
                          res.dual <= settings_.eps_abs + settings_.eps_rel * res.dual_scale;
      if (strict) {
        result_.box_path = true;
        result_.iterations = iterations;
        result_.proximal_iterations = 1;
        result_.active_count = q_count_;
        result_.primal_residual = res.primal;
        result_.dual_residual = res.dual;
        resid_.noalias() = q_ * x_;
        result_.objective = 0.5 * x_.dot(resid_) + c_.dot(x_);
        last_solved_ = true;
        structure_changed_ = true;  // the Goldfarb-Idnani working set was not built
        return finish(Status::solved, "solved", t_start);
      }
    }
    // Hand over to Goldfarb-Idnani, seeded with the last guess.
    for (Eigen::Index i = 0; i < n_; ++i) {
      const std::int8_t s = pd_set_[static_cast<std::size_t>(i)];
      seed_[static_cast<std::size_t>(i)] = s == 1    ? ActiveState::upper
                                           : s == -1 ? ActiveState::lower
                                                     : ActiveState::inactive;
    }
    have_seed_ = true;
  }
  if (structure_changed_ || have_seed_ || !settings_.warm_start || !active_set_still_valid())
    build_working_set();
  if (skipped_ > 0) {
    for (auto& f : in_set_)
      if (f == kSkipped) f = 0;
    skipped_ = 0;
  }
  if (!(rho_ > 0.0 && settings_.warm_start && last_solved_))
    x_center_.setZero();
  else
    x_center_ = x_;

  Status status = Status::solved;
  Residuals res{};
  const char* message = "solved";
  for (int outer = 1;; ++outer) {
    result_.proximal_iterations = outer;
    c_eff_ = c_;
    if (rho_ > 0.0) c_eff_.noalias() -= rho_ * x_center_;
    x0_ = -c_eff_;
    solve_q(x0_, 0);
    status = run_dual_active_set(t_start, iterations, max_iterations);
    if (status != Status::solved) break;
    extract_multipliers();
    compute_residuals(res);
    if (rho_ == 0.0) break;
    if (res.dual <= settings_.eps_abs + settings_.eps_rel * res.dual_scale) break;
    d_ = x_ - x_center_;
    if (outer >= 2 && check_dual_infeasibility()) {
      status = Status::dual_infeasible;
      break;
    }
    if (!(d_.lpNorm<Eigen::Infinity>() > 1e-15 * (1.0 + x_.lpNorm<Eigen::Infinity>()))) break;  // stalled
    if (outer >= settings_.max_proximal_iterations) {
      status = Status::max_iterations;
      message = "proximal iteration limit reached";
      break;
    }
    x_center_ = x_;
  }
  result_.iterations = iterations;
  result_.active_count = q_count_;

  // Active set for output and the next warm start.
  std::fill(state_.begin(), state_.end(), ActiveState::inactive);
  for (int j = 0; j < q_count_; ++j) {
    const Active& a = active_[static_cast<std::size_t>(j)];
    state_[static_cast<std::size_t>(a.row)] =
        a.equality ? ActiveState::equal : (a.sign > 0 ? ActiveState::lower : ActiveState::upper);
  }
  last_solved_ = false;

  switch (status) {
    case Status::solved: {
      const bool strict = res.primal <= settings_.eps_abs + settings_.eps_rel * res.primal_scale &&
                          res.dual <= settings_.eps_abs + settings_.eps_rel * res.dual_scale;
      const bool loose = res.primal <= settings_.eps_inaccurate * (1.0 + res.primal_scale) &&
                         res.dual <= settings_.eps_inaccurate * (1.0 + res.dual_scale);
      status = strict ? Status::solved : loose ? Status::solved_inaccurate : Status::numerical_error;
      message = strict  ? "solved"
                : loose ? "solved to eps_inaccurate only"
                        : "residuals exceed eps_inaccurate";
      result_.primal_residual = res.primal;
      result_.dual_residual = res.dual;
      resid_.noalias() = q_ * x_;
      result_.objective = 0.5 * x_.dot(resid_) + c_.dot(x_);
      last_solved_ = is_solved(status);
      break;
    }
    case Status::max_iterations:
    case Status::time_limit:
      extract_multipliers();
      compute_residuals(res);
      result_.primal_residual = res.primal;
      result_.dual_residual = res.dual;
      if (status == Status::time_limit)
        message = "time limit reached";
      else if (message == std::string_view("solved"))
        message = "iteration limit reached";
      break;
    case Status::primal_infeasible:
      message = "primal infeasible: y holds a Farkas certificate";
      result_.primal_residual = kInf;
      break;
    case Status::dual_infeasible:
      message = "dual infeasible (unbounded): x holds a recession direction";
      x_ = d_ / d_.lpNorm<Eigen::Infinity>();
      result_.objective = -kInf;
      y_box_.setZero();
      y_ineq_.setZero();
      y_eq_.setZero();
      structure_changed_ = true;
      break;
    case Status::numerical_error:
      message = "working-set factor lost positive definiteness";
      break;
    default:
      break;
  }
  return finish(status, message, t_start);
}

}  // namespace softgrasp::qp
