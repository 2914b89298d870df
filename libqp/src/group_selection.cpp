#include "softgrasp/qp/group_selection.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "dense_linalg.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::qp {
namespace {

using Eigen::Index;
using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Relative ridge floor of the paper rule's full fit when W^T W is singular.
constexpr double kRidgeFloor = 1e-12;

// Lower Cholesky factor of a symmetric positive semidefinite 3x3 matrix; a
// pivot lost to rounding (below 1e-14 of its diagonal) is set to zero and
// its column dropped, which is the pseudo-inverse treatment of that direction.
void chol3(const Mat3& s, Mat3& l) {
  l.setZero();
  for (int j = 0; j < 3; ++j) {
    double d = s(j, j);
    for (int p = 0; p < j; ++p) d -= l(j, p) * l(j, p);
    if (!(d > 1e-14 * std::abs(s(j, j))) || !(d > 0.0)) continue;  // zero pivot
    const double ljj = std::sqrt(d);
    l(j, j) = ljj;
    for (int i = j + 1; i < 3; ++i) {
      double v = s(i, j);
      for (int p = 0; p < j; ++p) v -= l(i, p) * l(j, p);
      l(i, j) = v / ljj;
    }
  }
}

// b <- L^{-1} b (zero pivots give zero components).
void solve_lower3(const Mat3& l, double* b) {
  for (int i = 0; i < 3; ++i) {
    double v = b[i];
    for (int p = 0; p < i; ++p) v -= l(i, p) * b[p];
    b[i] = l(i, i) > 0.0 ? v / l(i, i) : 0.0;
  }
}

// b <- L^{-T} b.
void solve_upper3(const Mat3& l, double* b) {
  for (int i = 2; i >= 0; --i) {
    double v = b[i];
    for (int p = i + 1; p < 3; ++p) v -= l(p, i) * b[p];
    b[i] = l(i, i) > 0.0 ? v / l(i, i) : 0.0;
  }
}

}  // namespace

std::string_view to_string(SelectionMethod method) noexcept {
  switch (method) {
    case SelectionMethod::kAutomatic:
      return "auto";
    case SelectionMethod::kExact:
      return "exact";
    case SelectionMethod::kSparse:
      return "sparse";
    case SelectionMethod::kPaper:
      return "paper";
  }
  return "unknown";
}

std::uint64_t binomial(std::uint64_t n, std::uint64_t k) noexcept {
  if (k > n) return 0;
  k = std::min(k, n - k);
  std::uint64_t r = 1;
  for (std::uint64_t i = 1; i <= k; ++i) {
    const std::uint64_t num = n - k + i;
    // r * num / i is exact at every step; guard the multiplication.
    if (r > std::numeric_limits<std::uint64_t>::max() / num) return std::numeric_limits<std::uint64_t>::max();
    r = r * num / i;
  }
  return r;
}

struct GroupSelector::Impl {
  SelectionSettings s;
  Index m = 0, n = 0;
  int k = 1;
  SelectionMethod method = SelectionMethod::kExact;
  bool full_gram = false;  // G = W^T W is formed (exact with k >= 2, paper primal form)

  Eigen::MatrixXd w, g;
  Eigen::VectorXd e, h, lower, upper;
  std::vector<Mat3> diag;  // G_gg
  double ee = 0.0, lambda = 0.0, max_diag = 0.0;
  bool w_ok = false, e_ok = false, b_ok = true, prepared = false;
  std::array<char, 160> msg{};

  // Incremental factor of the current subset (levels 0..k-1).
  std::vector<int> level_group;
  std::vector<Mat3> lblk;  // [level * k + col]
  std::vector<Vec3> yblk;
  std::vector<double> fpart;  // fpart[l] = sum of ||y||^2 over levels < l
  std::vector<double> best_f;
  std::vector<int> best_subset, chosen, in_subset;
  double best_value = 0.0;
  std::vector<RankEntry> ranking;
  std::vector<double> x_out, x_tmp;
  Eigen::VectorXd resid;
  std::uint64_t evaluated = 0;
  bool failed = false;

  // Bounded sub-QP on 3k variables (padding groups fixed at 0).
  std::unique_ptr<ActiveSetSolver> sub;
  Eigen::MatrixXd qsub;
  Eigen::VectorXd csub, lsub, usub;

  // Paper rule: the fit over all groups.
  Eigen::MatrixXd big;
  Eigen::VectorXd big_rhs, x_all;
  std::unique_ptr<ActiveSetSolver> full;
  std::vector<double> score;
  std::vector<int> order;

  // W^T e, e^T e and the Gram blocks, once per new W or e.
  void prepare() {
    if (prepared) return;
    h.noalias() = w.transpose() * e;
    ee = e.squaredNorm();
    if (full_gram) {
      detail::gram_in_place(w, g);
      for (Index gr = 0; gr < n; ++gr) diag[static_cast<std::size_t>(gr)] = g.block<3, 3>(3 * gr, 3 * gr);
    } else {
      for (Index gr = 0; gr < n; ++gr) {
        Mat3& d = diag[static_cast<std::size_t>(gr)];
        for (int j = 0; j < 3; ++j)
          for (int i = j; i < 3; ++i) d(i, j) = d(j, i) = w.col(3 * gr + i).dot(w.col(3 * gr + j));
      }
    }
    max_diag = 0.0;
    for (const Mat3& d : diag) max_diag = std::max(max_diag, d.diagonal().maxCoeff());
    lambda = s.ridge;
    fpart[0] = 0.0;
    prepared = true;
  }

  Mat3 block(int a, int b) const {
    if (a == b) return diag[static_cast<std::size_t>(a)];
    if (full_gram) return g.block<3, 3>(3 * a, 3 * b);
    Mat3 out;
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) out(i, j) = w.col(3 * a + i).dot(w.col(3 * b + j));
    return out;
  }

  // Factor row `level` for group gr, given levels < level: L blocks, y, fpart.
  void extend(int level, int gr) {
    level_group[static_cast<std::size_t>(level)] = gr;
    const std::size_t row = static_cast<std::size_t>(level) * static_cast<std::size_t>(k);
    Mat3 schur = block(gr, gr);
    schur.diagonal().array() += lambda;
    Vec3 rhs = h.segment<3>(3 * gr);
    for (int a = 0; a < level; ++a) {
      Mat3 lrow = block(gr, level_group[static_cast<std::size_t>(a)]);
      for (int b = 0; b < a; ++b)
        lrow.noalias() -=
            lblk[row + static_cast<std::size_t>(b)] *
            lblk[static_cast<std::size_t>(a) * static_cast<std::size_t>(k) + static_cast<std::size_t>(b)]
                .transpose();
      // lrow <- lrow L_aa^{-T}: each row r solves L_aa z = lrow(r, :)^T.
      const Mat3& laa =
          lblk[static_cast<std::size_t>(a) * static_cast<std::size_t>(k) + static_cast<std::size_t>(a)];
      for (int r = 0; r < 3; ++r) {
        double v[3] = {lrow(r, 0), lrow(r, 1), lrow(r, 2)};
        solve_lower3(laa, v);
        lrow(r, 0) = v[0];
        lrow(r, 1) = v[1];
        lrow(r, 2) = v[2];
      }
      lblk[row + static_cast<std::size_t>(a)] = lrow;
      schur.noalias() -= lrow * lrow.transpose();
      rhs.noalias() -= lrow * yblk[static_cast<std::size_t>(a)];
    }
    Mat3& lll = lblk[row + static_cast<std::size_t>(level)];
    chol3(schur, lll);
    double y[3] = {rhs(0), rhs(1), rhs(2)};
    solve_lower3(lll, y);
    yblk[static_cast<std::size_t>(level)] = Vec3(y[0], y[1], y[2]);
    fpart[static_cast<std::size_t>(level) + 1] =
        fpart[static_cast<std::size_t>(level)] + y[0] * y[0] + y[1] * y[1] + y[2] * y[2];
  }

  // x of the unconstrained fit on levels 0..count-1 (back substitution).
  void back_substitute(int count, double* x) const {
    for (int l = count - 1; l >= 0; --l) {
      double v[3] = {yblk[static_cast<std::size_t>(l)](0), yblk[static_cast<std::size_t>(l)](1),
                     yblk[static_cast<std::size_t>(l)](2)};
      for (int b = l + 1; b < count; ++b) {
        const Mat3& lb =
            lblk[static_cast<std::size_t>(b) * static_cast<std::size_t>(k) + static_cast<std::size_t>(l)];
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) v[i] -= lb(j, i) * x[3 * b + j];
      }
      solve_upper3(
          lblk[static_cast<std::size_t>(l) * static_cast<std::size_t>(k) + static_cast<std::size_t>(l)], v);
      x[3 * l] = v[0];
      x[3 * l + 1] = v[1];
      x[3 * l + 2] = v[2];
    }
  }

  bool inside_bounds(int count, const double* x) const {
    for (int l = 0; l < count; ++l) {
      const int gr = level_group[static_cast<std::size_t>(l)];
      for (int i = 0; i < 3; ++i) {
        const double v = x[3 * l + i];
        if (v < lower(3 * gr + i) || v > upper(3 * gr + i)) return false;
      }
    }
    return true;
  }

  // f of the subset on levels 0..count-1, with bounds if configured. If
  // prune_above is finite and the unconstrained f is >= it, the bounded QP is
  // skipped and the unconstrained value (a lower bound) returned. x (3 count)
  // receives the fit when want_x.
  double leaf_value(int count, double prune_above, double* x, bool want_x) {
    const double f_unc = std::max(ee - fpart[static_cast<std::size_t>(count)], 0.0);
    if (!s.bounded) {
      if (want_x) back_substitute(count, x);
      return f_unc;
    }
    back_substitute(count, x);
    if (inside_bounds(count, x)) return f_unc;
    if (f_unc >= prune_above) return f_unc;
    // Box QP: min 1/2 x^T (G_SS + lambda I) x - h_S^T x; f = e^T e + 2 * value.
    qsub.setIdentity();
    csub.setZero();
    lsub.setZero();
    usub.setZero();
    for (int a = 0; a < count; ++a) {
      const int ga = level_group[static_cast<std::size_t>(a)];
      for (int b = 0; b < count; ++b) {
        qsub.block<3, 3>(3 * a, 3 * b) = block(ga, level_group[static_cast<std::size_t>(b)]);
      }
      qsub.block<3, 3>(3 * a, 3 * a).diagonal().array() += lambda;
      csub.segment<3>(3 * a) = -h.segment<3>(3 * ga);
      lsub.segment<3>(3 * a) = lower.segment<3>(3 * ga);
      usub.segment<3>(3 * a) = upper.segment<3>(3 * ga);
    }
    sub->update_q(qsub);
    sub->update_c(csub);
    sub->update_bounds(lsub, usub);
    const SolveResult r = sub->solve();
    if (!is_solved(r.status)) {
      failed = true;
      return kInf;
    }
    for (int i = 0; i < 3 * count; ++i) x[i] = sub->x()(i);
    return std::max(ee + 2.0 * r.objective, 0.0);
  }

  // Records a full k-subset (levels 0..k-1) with value f.
  void record(double f) {
    ++evaluated;
    for (int l = 0; l < k; ++l) {
      double& b = best_f[static_cast<std::size_t>(level_group[static_cast<std::size_t>(l)])];
      b = std::min(b, f);
    }
    if (f < best_value) {
      best_value = f;
      for (int l = 0; l < k; ++l)
        best_subset[static_cast<std::size_t>(l)] = level_group[static_cast<std::size_t>(l)];
    }
  }

  double prune_bound() const {
    double worst = best_value;
    for (int l = 0; l < k; ++l)
      worst = std::max(worst, best_f[static_cast<std::size_t>(level_group[static_cast<std::size_t>(l)])]);
    return worst;
  }

  void enumerate(int level, int start) {
    for (int gr = start; gr <= static_cast<int>(n) - (k - level); ++gr) {
      extend(level, gr);
      if (level + 1 < k) {
        enumerate(level + 1, gr + 1);
      } else {
        record(leaf_value(k, s.bounded ? prune_bound() : kInf, x_tmp.data(), false));
      }
    }
  }

  void run_exact() { enumerate(0, 0); }

  void run_greedy_swap() {
    // Forward selection with exact refit.
    std::fill(in_subset.begin(), in_subset.end(), 0);
    for (int step = 0; step < k; ++step) {
      int best_g = -1;
      double best_step = kInf;
      for (int gr = 0; gr < n; ++gr) {
        if (in_subset[static_cast<std::size_t>(gr)]) continue;
        extend(step, gr);
        double f;
        if (step + 1 == k) {
          f = leaf_value(k, kInf, x_tmp.data(), false);
          record(f);
        } else {
          f = leaf_value(step + 1, kInf, x_tmp.data(), false);
        }
        if (f < best_step) {
          best_step = f;
          best_g = gr;
        }
      }
      chosen[static_cast<std::size_t>(step)] = best_g;
      in_subset[static_cast<std::size_t>(best_g)] = 1;
      extend(step, best_g);
    }
    double current = best_value;
    // Best-improvement swaps (for k = 1 the greedy step already was exhaustive).
    for (int sweep = 0; k > 1 && sweep < s.max_swap_sweeps; ++sweep) {
      int swap_pos = -1, swap_g = -1;
      double swap_value = current * (1.0 - 1e-12) - 1e-300;
      for (int pos = 0; pos < k; ++pos) {
        int l = 0;
        for (int q = 0; q < k; ++q)
          if (q != pos) extend(l++, chosen[static_cast<std::size_t>(q)]);
        for (int gr = 0; gr < n; ++gr) {
          if (in_subset[static_cast<std::size_t>(gr)]) continue;
          extend(k - 1, gr);
          const double f = leaf_value(k, kInf, x_tmp.data(), false);
          record(f);
          if (f < swap_value) {
            swap_value = f;
            swap_pos = pos;
            swap_g = gr;
          }
        }
      }
      if (swap_pos < 0) break;
      in_subset[static_cast<std::size_t>(chosen[static_cast<std::size_t>(swap_pos)])] = 0;
      in_subset[static_cast<std::size_t>(swap_g)] = 1;
      chosen[static_cast<std::size_t>(swap_pos)] = swap_g;
      current = swap_value;
    }
    for (int l = 0; l < k; ++l)
      best_subset[static_cast<std::size_t>(l)] = chosen[static_cast<std::size_t>(l)];
    best_value = current;
  }

  bool fit_all_groups() {
    const Index cols = 3 * n;
    if (s.bounded) {
      big = g;
      big.diagonal().array() += lambda;
      full->update_q(big);
      big_rhs = -h;
      full->update_c(big_rhs);
      full->update_bounds(lower, upper);
      if (!is_solved(full->solve().status)) return false;
      x_all = full->x();
      return true;
    }
    if (cols <= m) {
      big = g;
      big.diagonal().array() += lambda;
      if (detail::cholesky_lower_in_place(big) >= 0) {
        // W^T W singular (dependent candidate columns): retry with the floor.
        big = g;
        big.diagonal().array() += lambda + kRidgeFloor * std::max(max_diag, 1e-300);
        if (detail::cholesky_lower_in_place(big) >= 0) return false;
      }
      x_all = h;
      big.triangularView<Eigen::Lower>().solveInPlace(x_all);
      big.triangularView<Eigen::Lower>().transpose().solveInPlace(x_all);
      return true;
    }
    // Fewer rows than unknowns: x = W^T (W W^T + lambda I)^{-1} e, the
    // minimum-norm least-squares fit when ridge = 0.
    detail::outer_gram_in_place(w, big);
    const double floor = kRidgeFloor * std::max(big.diagonal().maxCoeff(), 1e-300);
    big.diagonal().array() += s.ridge + floor;
    if (detail::cholesky_lower_in_place(big) >= 0) return false;
    big_rhs = e;
    big.triangularView<Eigen::Lower>().solveInPlace(big_rhs);
    big.triangularView<Eigen::Lower>().transpose().solveInPlace(big_rhs);
    x_all.noalias() = w.transpose() * big_rhs;
    return true;
  }

  bool run_paper() {
    if (!fit_all_groups()) return false;
    for (int gr = 0; gr < n; ++gr) {
      score[static_cast<std::size_t>(gr)] = x_all.segment<3>(3 * gr).norm();
      order[static_cast<std::size_t>(gr)] = gr;
    }
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      const double sa = score[static_cast<std::size_t>(a)], sb = score[static_cast<std::size_t>(b)];
      return sa > sb || (sa == sb && a < b);
    });
    // Each group with the k-1 best others.
    for (int gr = 0; gr < n; ++gr) {
      extend(0, gr);
      int l = 1;
      for (int q = 0; l < k; ++q) {
        const int other = order[static_cast<std::size_t>(q)];
        if (other != gr) extend(l++, other);
      }
      const double f = leaf_value(k, kInf, x_tmp.data(), false);
      ++evaluated;
      best_f[static_cast<std::size_t>(gr)] = f;
    }
    for (int l = 0; l < k; ++l) best_subset[static_cast<std::size_t>(l)] = order[static_cast<std::size_t>(l)];
    return true;
  }
};

GroupSelector::GroupSelector() = default;
GroupSelector::~GroupSelector() = default;
GroupSelector::GroupSelector(GroupSelector&&) noexcept = default;
GroupSelector& GroupSelector::operator=(GroupSelector&&) noexcept = default;

GroupSelector::GroupSelector(const SelectionDimensions& dims, const SelectionSettings& settings) {
  setup(dims, settings);
}

void GroupSelector::setup(const SelectionDimensions& dims, const SelectionSettings& settings) {
  if (dims.rows < 1 || dims.groups < 1)
    throw core::InputError("libqp::GroupSelector::setup: rows and groups must be >= 1 (got rows = " +
                           std::to_string(dims.rows) + ", groups = " + std::to_string(dims.groups) + ")");
  if (dims.k < 1 || dims.k > dims.groups)
    throw core::InputError("libqp::GroupSelector::setup: k must be in [1, groups = " +
                           std::to_string(dims.groups) + "], got " + std::to_string(dims.k));
  if (!std::isfinite(settings.ridge) || settings.ridge < 0.0)
    throw core::InputError("libqp::GroupSelector::setup: ridge must be finite and >= 0");
  auto impl = std::make_unique<Impl>();
  Impl& p = *impl;
  p.s = settings;
  p.m = dims.rows;
  p.n = dims.groups;
  p.k = dims.k;
  SelectionMethod method = settings.method;
  if (method == SelectionMethod::kAutomatic)
    method = binomial(static_cast<std::uint64_t>(dims.groups), static_cast<std::uint64_t>(dims.k)) <=
                     settings.max_enumeration
                 ? SelectionMethod::kExact
                 : SelectionMethod::kSparse;
  p.method = method;
  const Index cols = 3 * p.n;
  p.full_gram = (method == SelectionMethod::kExact && p.k >= 2) ||
                (method == SelectionMethod::kPaper && (cols <= p.m || settings.bounded));
  p.w = Eigen::MatrixXd::Zero(p.m, cols);
  p.g = p.full_gram ? Eigen::MatrixXd::Zero(cols, cols) : Eigen::MatrixXd();
  p.e = Eigen::VectorXd::Zero(p.m);
  p.h = Eigen::VectorXd::Zero(cols);
  p.lower = Eigen::VectorXd::Constant(cols, -kInf);
  p.upper = Eigen::VectorXd::Constant(cols, kInf);
  p.diag.assign(static_cast<std::size_t>(p.n), Mat3::Zero());
  const auto ku = static_cast<std::size_t>(p.k);
  p.level_group.assign(ku, 0);
  p.lblk.assign(ku * ku, Mat3::Zero());
  p.yblk.assign(ku, Vec3::Zero());
  p.fpart.assign(ku + 1, 0.0);
  p.best_f.assign(static_cast<std::size_t>(p.n), kInf);
  p.best_subset.assign(ku, 0);
  p.chosen.assign(ku, 0);
  p.in_subset.assign(static_cast<std::size_t>(p.n), 0);
  p.ranking.assign(static_cast<std::size_t>(p.n), RankEntry{});
  p.x_out.assign(3 * ku, 0.0);
  p.x_tmp.assign(3 * ku, 0.0);
  p.resid = Eigen::VectorXd::Zero(p.m);
  if (settings.bounded) {
    p.sub = std::make_unique<ActiveSetSolver>(QpDimensions{3 * p.k, 0, 0}, settings.qp);
    p.qsub = Eigen::MatrixXd::Identity(3 * p.k, 3 * p.k);
    p.csub = Eigen::VectorXd::Zero(3 * p.k);
    p.lsub = Eigen::VectorXd::Zero(3 * p.k);
    p.usub = Eigen::VectorXd::Zero(3 * p.k);
  }
  if (method == SelectionMethod::kPaper) {
    const Index sz = (cols <= p.m || settings.bounded) ? cols : p.m;
    p.big = Eigen::MatrixXd::Zero(sz, sz);
    p.big_rhs = Eigen::VectorXd::Zero(settings.bounded ? cols : sz);
    p.x_all = Eigen::VectorXd::Zero(cols);
    if (settings.bounded) p.full = std::make_unique<ActiveSetSolver>(QpDimensions{cols, 0, 0}, settings.qp);
    p.score.assign(static_cast<std::size_t>(p.n), 0.0);
    p.order.assign(static_cast<std::size_t>(p.n), 0);
  }
  p.w_ok = p.e_ok = false;
  p.b_ok = true;
  std::snprintf(p.msg.data(), p.msg.size(), "W and e not given yet");
  impl_ = std::move(impl);
  dims_ = dims;
  method_ = method;
}

bool GroupSelector::update_w(const Eigen::Ref<const Eigen::MatrixXd>& w) {
  if (!impl_) return false;
  Impl& p = *impl_;
  p.w_ok = false;
  if (w.rows() != p.m || w.cols() != 3 * p.n) {
    std::snprintf(p.msg.data(), p.msg.size(), "W must be %lld x %lld (got %lld x %lld)",
                  static_cast<long long>(p.m), static_cast<long long>(3 * p.n),
                  static_cast<long long>(w.rows()), static_cast<long long>(w.cols()));
    return false;
  }
  for (Index j = 0; j < w.cols(); ++j)
    for (Index i = 0; i < w.rows(); ++i)
      if (!std::isfinite(w(i, j))) {
        std::snprintf(p.msg.data(), p.msg.size(), "W(%lld, %lld) is not finite", static_cast<long long>(i),
                      static_cast<long long>(j));
        return false;
      }
  p.w = w;
  p.w_ok = true;
  p.prepared = false;
  return true;
}

bool GroupSelector::update_e(const Eigen::Ref<const Eigen::VectorXd>& e) {
  if (!impl_) return false;
  Impl& p = *impl_;
  p.e_ok = false;
  if (e.size() != p.m) {
    std::snprintf(p.msg.data(), p.msg.size(), "e must have %lld entries (got %lld)",
                  static_cast<long long>(p.m), static_cast<long long>(e.size()));
    return false;
  }
  for (Index i = 0; i < e.size(); ++i)
    if (!std::isfinite(e(i))) {
      std::snprintf(p.msg.data(), p.msg.size(), "e(%lld) is not finite", static_cast<long long>(i));
      return false;
    }
  p.e = e;
  p.e_ok = true;
  p.prepared = false;
  return true;
}

bool GroupSelector::update_bounds(const Eigen::Ref<const Eigen::VectorXd>& lower,
                                  const Eigen::Ref<const Eigen::VectorXd>& upper) {
  if (!impl_) return false;
  Impl& p = *impl_;
  p.b_ok = false;
  if (lower.size() != 3 * p.n || upper.size() != 3 * p.n) {
    std::snprintf(p.msg.data(), p.msg.size(), "bounds must have 3n = %lld entries",
                  static_cast<long long>(3 * p.n));
    return false;
  }
  for (Index i = 0; i < lower.size(); ++i)
    if (std::isnan(lower(i)) || std::isnan(upper(i)) || lower(i) > upper(i) || lower(i) == kInf ||
        upper(i) == -kInf) {
      std::snprintf(p.msg.data(), p.msg.size(), "bounds of entry %lld are NaN or empty",
                    static_cast<long long>(i));
      return false;
    }
  p.lower = lower;
  p.upper = upper;
  p.b_ok = true;
  return true;
}

double GroupSelector::evaluate_subset(std::span<const int> groups, double* x_out) {
  if (!impl_ || groups.empty() || groups.size() > static_cast<std::size_t>(impl_->k)) return kInf;
  Impl& p = *impl_;
  if (!p.w_ok || !p.e_ok || !p.b_ok) return kInf;
  p.prepare();
  for (std::size_t l = 0; l < groups.size(); ++l) {
    if (groups[l] < 0 || groups[l] >= p.n) return kInf;
    p.extend(static_cast<int>(l), groups[l]);
  }
  double* x = x_out != nullptr ? x_out : p.x_tmp.data();
  return p.leaf_value(static_cast<int>(groups.size()), kInf, x, true);
}

SelectionResult GroupSelector::select() {
  const double t0 = now_seconds();
  SelectionResult r;
  r.method = method_;
  if (!impl_) {
    r.message = "selector is not set up";
    return r;
  }
  Impl& p = *impl_;
  if (!p.w_ok || !p.e_ok || !p.b_ok) {
    r.message = p.msg.data();
    r.solve_time = now_seconds() - t0;
    return r;
  }
  p.prepare();
  std::fill(p.best_f.begin(), p.best_f.end(), kInf);
  p.best_value = kInf;
  p.evaluated = 0;
  p.failed = false;
  p.fpart[0] = 0.0;

  bool ok = true;
  switch (p.method) {
    case SelectionMethod::kExact:
      p.run_exact();
      break;
    case SelectionMethod::kSparse:
      p.run_greedy_swap();
      break;
    case SelectionMethod::kPaper:
      ok = p.run_paper();
      break;
    case SelectionMethod::kAutomatic:
      ok = false;
      break;
  }
  if (!ok || p.failed) {
    r.status = Status::numerical_error;
    r.message = "a factorisation or a bounded sub-problem failed";
    r.solve_time = now_seconds() - t0;
    return r;
  }
  // Chosen groups ascending, their fit and residual.
  std::sort(p.best_subset.begin(), p.best_subset.end());
  const std::span<const int> chosen(p.best_subset.data(), p.best_subset.size());
  const double f = evaluate_subset(chosen, p.x_out.data());
  p.resid = -p.e;
  for (int l = 0; l < p.k; ++l) {
    const Eigen::Map<const Vec3> xg(p.x_out.data() + 3 * l);
    p.resid.noalias() += p.w.middleCols<3>(3 * p.best_subset[static_cast<std::size_t>(l)]) * xg;
  }
  // Ranking.
  for (Index gr = 0; gr < p.n; ++gr) {
    RankEntry& re = p.ranking[static_cast<std::size_t>(gr)];
    re.group = static_cast<int>(gr);
    re.objective = p.best_f[static_cast<std::size_t>(gr)];
    re.score = p.method == SelectionMethod::kPaper ? p.score[static_cast<std::size_t>(gr)] : re.objective;
  }
  if (p.method == SelectionMethod::kPaper) {
    std::sort(p.ranking.begin(), p.ranking.end(), [](const RankEntry& a, const RankEntry& b) {
      return a.score > b.score || (a.score == b.score && a.group < b.group);
    });
  } else {
    std::sort(p.ranking.begin(), p.ranking.end(), [](const RankEntry& a, const RankEntry& b) {
      return a.objective < b.objective || (a.objective == b.objective && a.group < b.group);
    });
  }
  r.status = Status::solved;
  r.groups = chosen;
  r.x = std::span<const double>(p.x_out.data(), p.x_out.size());
  r.objective = f;
  r.residual = p.resid.norm();
  r.ranking = std::span<const RankEntry>(p.ranking.data(), p.ranking.size());
  r.subsets_evaluated = p.evaluated;
  r.message = "solved";
  r.solve_time = now_seconds() - t0;
  return r;
}

}  // namespace softgrasp::qp
