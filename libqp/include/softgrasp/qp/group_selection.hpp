#pragma once
// Group-sparse grasp selection: choose k of n candidate grasp points.
//
// W is m x 3n (one block of 3 columns per candidate: the compliance from a
// force at that candidate to the m feature coordinates), e the desired
// feature displacement (m). For a subset S of k groups the fit is
//
//   f(S) = min_x ||W_S x - e||^2 + ridge ||x||^2   [ + box bounds on x ]
//
// (the free candidates carry no force, so W_S is the column sub-block; see
// paper/NOTES.md). Methods:
//   exact         : every C(n, k) subset, by depth-first enumeration with
//                   block-incremental Cholesky on the Gram matrix G = W^T W
//                   (formed once, O(m (3n)^2)); each leaf is one 3x3 block
//                   row of the factor, O(k^2) 3x3 blocks. f = e^T e - ||y||^2
//                   with L y = W_S^T e. With bounds, a leaf whose unconstrained
//                   x leaves the box is re-solved as a 3k-variable box QP
//                   (ActiveSetSolver), skipped when its unconstrained f already
//                   cannot improve any record (the bounded f is never lower).
//                   k = 1 needs only the 3x3 diagonal blocks, O(9 m n).
//   sparse        : the fallback when C(n, k) is too large: forward selection
//                   with exact refit (add the group that minimises f of the
//                   enlarged set), then best-improvement single swaps until no
//                   swap improves f (or max_swap_sweeps).
//   paper         : the paper's rule (eq. 10-11): fit all groups at once,
//                   rank by ||x_g||, take the top k; x is then re-fitted on
//                   the chosen groups alone.
//   automatic     : exact if C(n, k) <= max_enumeration, else sparse.
//
// Ranking of all candidates, per method (RankEntry::objective):
//   exact         : min f(S) over all k-subsets S containing g (exact);
//   sparse        : min f(S) over the k-subsets the method evaluated that
//                   contain g (each non-chosen g is evaluated at least in the
//                   last greedy step and in every swap sweep: an upper bound on
//                   the exact value);
//   paper         : f({g} + the k-1 best other groups by ||x||), i.e. what the
//                   rule would achieve if g were forced in; for k = 1, f({g}).
// Entries are sorted by objective (exact, sparse) or by score = ||x_g||
// descending (paper); score = objective for the first two.
//
// Bounds (optional): a box lower <= x <= upper on each group's 3 entries
// (3n vectors, +-inf allowed). A norm bound ||x_g|| <= F is not a QP; use the
// box |x_g,i| <= F (its circumscribed box) or a tighter polyhedron instead.
//
// Rank deficiency (e.g. 3k > m with ridge = 0): the 3x3 block Cholesky is
// semidefinite (a pivot below 1e-14 of its diagonal is dropped, i.e. that
// direction gets the pseudo-inverse treatment), so f(S) is still the exact
// least-squares value. The paper rule's full fit over all groups uses the
// minimum-norm form x = W^T (W W^T + ridge I)^{-1} e when 3n > m, and adds a
// ridge of 1e-12 max_j (W^T W)_jj only if W^T W itself fails to factorise.
//
// Real-time contract: setup() allocates for (m, n, k, method); update_*()
// and select() allocate nothing and never throw.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/qp/active_set_solver.hpp"
#include "softgrasp/qp/settings.hpp"
#include "softgrasp/qp/status.hpp"

namespace softgrasp::qp {

/// The names and values match planner::GraspMethod (which adds the distance
/// baseline): the planner maps its method onto these in one place.
enum class SelectionMethod : std::uint8_t { kAutomatic, kExact, kSparse, kPaper };

/// "auto", "exact", "sparse", "paper": the planner's names.
[[nodiscard]] std::string_view to_string(SelectionMethod method) noexcept;

struct SelectionDimensions {
  Eigen::Index rows = 0;    ///< m: rows of W (3 x number of features).
  Eigen::Index groups = 0;  ///< n: candidate points (W has 3n columns).
  int k = 1;                ///< Groups to choose, 1 <= k <= n.
};

struct SelectionSettings {
  SelectionMethod method = SelectionMethod::kAutomatic;
  double ridge = 0.0;                         ///< >= 0, weight of ||x||^2 (units of W^2).
  bool bounded = false;                       ///< Apply update_bounds() boxes to each group's x.
  std::uint64_t max_enumeration = 2'000'000;  ///< automatic: exact if C(n, k) <= this.
  int max_swap_sweeps = 50;                   ///< sparse: swap passes at most.
  Settings qp{};                              ///< Settings of the bounded sub-QPs.
};

struct RankEntry {
  int group = -1;
  double score = 0.0;      ///< Sort key (see the header comment).
  double objective = 0.0;  ///< Best f found for a k-subset containing this group.
};

struct SelectionResult {
  Status status = Status::invalid_input;
  SelectionMethod method = SelectionMethod::kAutomatic;  ///< The method actually run.
  std::span<const int> groups;                           ///< Chosen groups, ascending.
  std::span<const double> x;                             ///< 3k forces of the chosen groups, in groups order.
  double objective = 0.0;                                ///< f(chosen) = ||W_S x - e||^2 + ridge ||x||^2.
  double residual = 0.0;                                 ///< ||W_S x - e||_2, computed explicitly.
  std::span<const RankEntry> ranking;                    ///< All n candidates (see the header comment).
  std::uint64_t subsets_evaluated = 0;
  double solve_time = 0.0;  ///< s.
  std::string_view message;
};

class GroupSelector {
 public:
  GroupSelector();
  explicit GroupSelector(const SelectionDimensions& dims, const SelectionSettings& settings = {});
  ~GroupSelector();
  GroupSelector(GroupSelector&&) noexcept;
  GroupSelector& operator=(GroupSelector&&) noexcept;

  /// Allocates for the dimensions and the (resolved) method. Throws
  /// core::InputError for rows < 1, groups < 1, k outside [1, groups],
  /// or a negative / non-finite ridge.
  void setup(const SelectionDimensions& dims, const SelectionSettings& settings = {});

  bool update_w(const Eigen::Ref<const Eigen::MatrixXd>& w);  ///< m x 3n; false on size/NaN.
  bool update_e(const Eigen::Ref<const Eigen::VectorXd>& e);  ///< m.
  bool update_bounds(const Eigen::Ref<const Eigen::VectorXd>& lower,
                     const Eigen::Ref<const Eigen::VectorXd>& upper);  ///< 3n each.

  /// Runs the method. Never allocates, never throws. The spans in the
  /// result point into the selector and stay valid until the next select().
  SelectionResult select();

  /// Evaluates f for an arbitrary subset of distinct groups (sizes 1..k, any
  /// order); writes its 3|S| forces to x_out if non-null. Returns +inf if the
  /// data are invalid or the subset is out of range. Allocation-free.
  double evaluate_subset(std::span<const int> groups, double* x_out = nullptr);

  [[nodiscard]] SelectionMethod resolved_method() const { return method_; }
  [[nodiscard]] const SelectionDimensions& dimensions() const { return dims_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  SelectionDimensions dims_{};
  SelectionMethod method_ = SelectionMethod::kAutomatic;
};

/// C(n, k), saturating at UINT64_MAX.
[[nodiscard]] std::uint64_t binomial(std::uint64_t n, std::uint64_t k) noexcept;

}  // namespace softgrasp::qp
