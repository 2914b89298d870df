// GroupSelector: exact enumeration against brute force (unbounded and
// bounded), the paper's rule against a direct dense solve, the fallback's
// regret against exact enumeration (printed), and the real-time contract.

#include "softgrasp/qp/group_selection.hpp"

#include <fmt/core.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "selection_test_support.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/test_support/alloc_counter.hpp"

namespace softgrasp::qp {
namespace {

using testing::Rng;
using testing::SelectionInstance;

GroupSelector make_selector(const SelectionInstance& s, int k, SelectionSettings settings) {
  GroupSelector sel({s.w.rows(), s.w.cols() / 3, k}, settings);
  EXPECT_TRUE(sel.update_w(s.w));
  EXPECT_TRUE(sel.update_e(s.e));
  return sel;
}

TEST(GroupSelection, BinomialSaturates) {
  EXPECT_EQ(binomial(20, 2), 190u);
  EXPECT_EQ(binomial(500, 1), 500u);
  EXPECT_EQ(binomial(500, 2), 124750u);
  EXPECT_EQ(binomial(60, 30), 118264581564861424u);
  EXPECT_EQ(binomial(1000, 500), std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(binomial(3, 5), 0u);
}

TEST(GroupSelection, ExactAgreesWithBruteForce) {
  int instances = 0;
  for (int seed = 0; seed < 60; ++seed) {
    Rng rng(static_cast<std::uint64_t>(seed) + 17u);
    const int n = 4 + seed % 9;
    const int k = 1 + seed % 3;
    if (k > n) continue;
    const Eigen::Index m = seed % 4 == 0 ? 3 * k - 1 : 12 + seed % 30;  // includes 3k > m (rank deficient)
    const double ridge = seed % 2 == 0 ? 0.0 : 0.1;
    const SelectionInstance s = seed % 3 == 0
                                    ? testing::kernel_instance(std::max<Eigen::Index>(m, 3), n, k, rng)
                                    : testing::gaussian_instance(m, n, k, rng);
    SelectionSettings settings;
    settings.method = SelectionMethod::kExact;
    settings.ridge = ridge;
    GroupSelector sel = make_selector(s, k, settings);
    const SelectionResult r = sel.select();
    ASSERT_EQ(r.status, Status::solved) << r.message;
    // Brute force: every subset by QR.
    std::vector<double> best_g(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
    double best = std::numeric_limits<double>::infinity();
    testing::for_each_subset(n, k, [&](const std::vector<int>& sub) {
      const double f = testing::brute_fit(s, sub, ridge);
      best = std::min(best, f);
      for (int g : sub)
        best_g[static_cast<std::size_t>(g)] = std::min(best_g[static_cast<std::size_t>(g)], f);
    });
    const double tol = 1e-8 * (1.0 + s.e.squaredNorm());
    EXPECT_NEAR(r.objective, best, tol) << "seed " << seed;
    EXPECT_EQ(r.subsets_evaluated, binomial(static_cast<std::uint64_t>(n), static_cast<std::uint64_t>(k)));
    ASSERT_EQ(r.ranking.size(), static_cast<std::size_t>(n));
    for (std::size_t i = 0; i < r.ranking.size(); ++i) {
      EXPECT_NEAR(r.ranking[i].objective, best_g[static_cast<std::size_t>(r.ranking[i].group)], tol) << seed;
      if (i > 0) {
        EXPECT_LE(r.ranking[i - 1].objective, r.ranking[i].objective);
      }
    }
    // The reported residual is recomputed from W, x and e.
    Eigen::VectorXd res = -s.e;
    for (int l = 0; l < k; ++l)
      res += s.w.middleCols(3 * r.groups[static_cast<std::size_t>(l)], 3) *
             Eigen::Map<const Eigen::Vector3d>(r.x.data() + 3 * l);
    EXPECT_NEAR(r.residual, res.norm(), 1e-9 * (1.0 + res.norm()));
    Eigen::Map<const Eigen::VectorXd> x(r.x.data(), static_cast<Eigen::Index>(r.x.size()));
    EXPECT_NEAR(r.objective, res.squaredNorm() + ridge * x.squaredNorm(), tol);
    ++instances;
  }
  EXPECT_GT(instances, 50);
}

TEST(GroupSelection, BoundedExactAgreesWithBruteForceQp) {
  for (int seed = 0; seed < 12; ++seed) {
    Rng rng(static_cast<std::uint64_t>(seed) + 400u);
    const int n = 5, k = 1 + seed % 2;
    const SelectionInstance s = testing::gaussian_instance(15, n, k, rng);
    Eigen::VectorXd lo(3 * n), hi(3 * n);
    for (int i = 0; i < 3 * n; ++i) {
      lo(i) = -testing::uniform(rng, 0.05, 0.6);
      hi(i) = testing::uniform(rng, 0.05, 0.6);
    }
    SelectionSettings settings;
    settings.method = SelectionMethod::kExact;
    settings.bounded = true;
    settings.ridge = 0.01;
    GroupSelector sel({15, n, k}, settings);
    ASSERT_TRUE(sel.update_w(s.w));
    ASSERT_TRUE(sel.update_e(s.e));
    ASSERT_TRUE(sel.update_bounds(lo, hi));
    const SelectionResult r = sel.select();
    ASSERT_EQ(r.status, Status::solved);
    // Brute force: each subset as a box QP solved by enumerating active sets.
    double best = std::numeric_limits<double>::infinity();
    std::vector<double> best_g(static_cast<std::size_t>(n), best);
    testing::for_each_subset(n, k, [&](const std::vector<int>& sub) {
      const Eigen::Index d = 3 * k;
      Eigen::MatrixXd ws(15, d);
      QpProblem p = QpProblem::zeros({d, 0, 0});
      for (int j = 0; j < k; ++j) {
        ws.middleCols(3 * j, 3) = s.w.middleCols(3 * sub[static_cast<std::size_t>(j)], 3);
        p.lower.segment(3 * j, 3) = lo.segment(3 * sub[static_cast<std::size_t>(j)], 3);
        p.upper.segment(3 * j, 3) = hi.segment(3 * sub[static_cast<std::size_t>(j)], 3);
      }
      p.q = 2.0 * (ws.transpose() * ws + 0.01 * Eigen::MatrixXd::Identity(d, d));
      p.c = -2.0 * ws.transpose() * s.e;
      const auto ref = testing::brute_force(p);
      ASSERT_TRUE(ref.feasible);
      const double f = ref.objective + s.e.squaredNorm();
      best = std::min(best, f);
      for (int g : sub)
        best_g[static_cast<std::size_t>(g)] = std::min(best_g[static_cast<std::size_t>(g)], f);
    });
    const double tol = 1e-8 * (1.0 + s.e.squaredNorm());
    EXPECT_NEAR(r.objective, best, tol) << seed;
    for (const RankEntry& re : r.ranking)
      EXPECT_NEAR(re.objective, best_g[static_cast<std::size_t>(re.group)], tol);
    for (std::size_t i = 0; i < r.x.size(); ++i) {
      const int g = r.groups[i / 3];
      EXPECT_GE(r.x[i], lo(3 * g + static_cast<Eigen::Index>(i % 3)) - 1e-12);
      EXPECT_LE(r.x[i], hi(3 * g + static_cast<Eigen::Index>(i % 3)) + 1e-12);
    }
  }
}

TEST(GroupSelection, PaperRuleRanksTheFullFitByForceNorm) {
  for (const Eigen::Index m : {90, 30}) {  // 3n <= m (primal) and 3n > m (minimum-norm dual form)
    Rng rng(static_cast<std::uint64_t>(m));
    const int n = 20, k = 2;
    const SelectionInstance s = testing::gaussian_instance(m, n, k, rng);
    SelectionSettings settings;
    settings.method = SelectionMethod::kPaper;
    GroupSelector sel = make_selector(s, k, settings);
    const SelectionResult r = sel.select();
    ASSERT_EQ(r.status, Status::solved);
    const Eigen::VectorXd x_all = s.w.completeOrthogonalDecomposition().solve(s.e);  // min-norm LS
    std::vector<int> order(n);
    for (int g = 0; g < n; ++g) order[static_cast<std::size_t>(g)] = g;
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return x_all.segment<3>(3 * a).norm() > x_all.segment<3>(3 * b).norm(); });
    std::vector<int> top(order.begin(), order.begin() + k);
    std::sort(top.begin(), top.end());
    EXPECT_THAT(std::vector<int>(r.groups.begin(), r.groups.end()), ::testing::ElementsAreArray(top)) << m;
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(r.ranking[static_cast<std::size_t>(i)].group, order[static_cast<std::size_t>(i)]) << m;
      EXPECT_NEAR(r.ranking[static_cast<std::size_t>(i)].score,
                  x_all.segment<3>(3 * order[static_cast<std::size_t>(i)]).norm(), 1e-6);
    }
    EXPECT_NEAR(r.objective, testing::brute_fit(s, top, 0.0), 1e-8 * (1.0 + s.e.squaredNorm()));
  }
}

// The fallback's regret against exact enumeration, on random instances of
// two families; printed so it can be quoted (docs/bench/libqp.md).
TEST(GroupSelection, FallbackRegretAgainstExact) {
  struct Stats {
    int cases = 0, optimal = 0;
    double sum = 0.0, worst = 0.0;
    void add(double f, double f_exact, double ee) {
      const double regret = (f - f_exact) / ee;  // share of ||e||^2 left unexplained in excess of exact
      ++cases;
      optimal += regret <= 1e-12;
      sum += regret;
      worst = std::max(worst, regret);
    }
  };
  for (const int n : {20, 40}) {
    for (const int family : {0, 1, 2}) {  // gaussian W, kernel W, kernel W with an unstructured e
      const bool kernel = family > 0;
      for (const int k : {2, 3}) {
        Stats greedy, paper;
        for (int seed = 0; seed < 40; ++seed) {
          Rng rng(static_cast<std::uint64_t>(seed) * 7u + static_cast<std::uint64_t>(k) +
                  static_cast<std::uint64_t>(family) * 1000u + static_cast<std::uint64_t>(n) * 100000u);
          const Eigen::Index m = kernel ? 75 : 45;
          SelectionInstance s =
              kernel ? testing::kernel_instance(m, n, k, rng) : testing::gaussian_instance(m, n, k, rng);
          if (family == 2) s.e = testing::gaussian_vector(m, rng);  // no planted k-group structure
          SelectionSettings st;
          st.method = SelectionMethod::kExact;
          const double f_exact = make_selector(s, k, st).select().objective;
          st.method = SelectionMethod::kSparse;
          const SelectionResult rg = make_selector(s, k, st).select();
          st.method = SelectionMethod::kPaper;
          st.ridge = 0.0;
          const SelectionResult rp = make_selector(s, k, st).select();
          const double ee = s.e.squaredNorm();
          ASSERT_GE(rg.objective, f_exact - 1e-9 * ee);
          ASSERT_GE(rp.objective, f_exact - 1e-9 * ee);
          greedy.add(rg.objective, f_exact, ee);
          paper.add(rp.objective, f_exact, ee);
        }
        const char* fam = family == 0 ? "gaussian" : family == 1 ? "kernel" : "kernel, random e";
        fmt::print(
            "[libqp] regret vs exact ({} W, n={}, k={}, {} instances): sparse optimal {}/{}, "
            "mean {:.2e}, max {:.2e}; paper optimal {}/{}, mean {:.2e}, max {:.2e} "
            "(regret = (f - f_exact) / ||e||^2)\n",
            fam, n, k, greedy.cases, greedy.optimal, greedy.cases, greedy.sum / greedy.cases, greedy.worst,
            paper.optimal, paper.cases, paper.sum / paper.cases, paper.worst);
        // Regression guards for the heuristic, set from the measured figures:
        // with a planted k-group target it finds the optimum almost always; with
        // an unstructured target (the hard case: it was 65-88 % when measured)
        // at least half the time. Mean regret stays below 2 % of ||e||^2.
        EXPECT_GE(greedy.optimal * 10, greedy.cases * (family == 2 ? 5 : 8)) << fam << " k=" << k;
        EXPECT_LE(greedy.sum / greedy.cases, 0.02) << fam << " k=" << k;
      }
    }
  }
}

TEST(GroupSelection, AutomaticFallsBackWhenEnumerationIsTooLarge) {
  Rng rng(5);
  const SelectionInstance s = testing::gaussian_instance(40, 30, 3, rng);
  SelectionSettings st;
  st.max_enumeration = 1000;  // C(30, 3) = 4060
  GroupSelector sel = make_selector(s, 3, st);
  EXPECT_EQ(sel.resolved_method(), SelectionMethod::kSparse);
  const SelectionResult r = sel.select();
  EXPECT_EQ(r.status, Status::solved);
  EXPECT_EQ(r.method, SelectionMethod::kSparse);
  st.max_enumeration = 5000;
  EXPECT_EQ(make_selector(s, 3, st).resolved_method(), SelectionMethod::kExact);
}

TEST(GroupSelection, EvaluateSubsetMatchesBruteForceBeforeAndAfterSelect) {
  Rng rng(23);
  const SelectionInstance s = testing::gaussian_instance(30, 8, 3, rng);
  SelectionSettings st;
  st.ridge = 0.05;
  GroupSelector sel = make_selector(s, 3, st);
  const std::vector<int> subset{5, 1, 6};
  double x[9];
  const double before = sel.evaluate_subset(subset, x);
  EXPECT_NEAR(before, testing::brute_fit(s, subset, 0.05), 1e-9 * (1.0 + s.e.squaredNorm()));
  const SelectionResult r = sel.select();
  EXPECT_NEAR(sel.evaluate_subset(r.groups), r.objective, 1e-12 * (1.0 + r.objective));
  EXPECT_NEAR(sel.evaluate_subset(subset), before, 1e-12 * (1.0 + before));
  const std::vector<int> out_of_range{1, 9};
  EXPECT_EQ(sel.evaluate_subset(out_of_range), std::numeric_limits<double>::infinity());
}

TEST(GroupSelection, InvalidInput) {
  EXPECT_THROW(GroupSelector({10, 5, 0}), core::InputError);
  EXPECT_THROW(GroupSelector({10, 5, 6}), core::InputError);
  EXPECT_THROW(GroupSelector({0, 5, 1}), core::InputError);
  SelectionSettings bad;
  bad.ridge = -1.0;
  EXPECT_THROW(GroupSelector({10, 5, 1}, bad), core::InputError);
  GroupSelector sel({10, 5, 2});
  EXPECT_EQ(sel.select().status, Status::invalid_input);  // no data yet
  Eigen::MatrixXd w = Eigen::MatrixXd::Random(10, 15);
  EXPECT_FALSE(sel.update_w(Eigen::MatrixXd::Random(10, 14)));
  w(3, 4) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(sel.update_w(w));
  EXPECT_TRUE(sel.update_e(Eigen::VectorXd::Random(10)));
  SelectionResult r = sel.select();
  EXPECT_EQ(r.status, Status::invalid_input);
  EXPECT_THAT(std::string(r.message), ::testing::HasSubstr("W(3, 4) is not finite"));
  w(3, 4) = 0.0;
  EXPECT_TRUE(sel.update_w(w));
  EXPECT_EQ(sel.select().status, Status::solved);
  EXPECT_FALSE(sel.update_bounds(Eigen::VectorXd::Ones(15), Eigen::VectorXd::Zero(15)));
  EXPECT_EQ(sel.select().status, Status::invalid_input);
}

TEST(GroupSelection, SelectDoesNotAllocate) {
  Rng rng(11);
  const SelectionInstance s = testing::gaussian_instance(225, 100, 2, rng);
  Eigen::VectorXd lo = Eigen::VectorXd::Constant(300, -0.5), hi = Eigen::VectorXd::Constant(300, 0.5);
  struct Case {
    SelectionMethod method;
    int k;
    bool bounded;
  };
  for (const Case c : {Case{SelectionMethod::kExact, 1, false}, Case{SelectionMethod::kExact, 2, false},
                       Case{SelectionMethod::kExact, 2, true}, Case{SelectionMethod::kSparse, 3, false},
                       Case{SelectionMethod::kSparse, 2, true}, Case{SelectionMethod::kPaper, 2, false},
                       Case{SelectionMethod::kPaper, 1, true}}) {
    SelectionSettings st;
    st.method = c.method;
    st.bounded = c.bounded;
    GroupSelector sel({225, 100, c.k}, st);
    softgrasp::test_support::AllocationCounter counter;
    sel.update_w(s.w);
    sel.update_e(s.e);
    sel.update_bounds(lo, hi);
    const SelectionResult r = sel.select();
    EXPECT_EQ(counter.allocations(), 0u) << to_string(c.method) << " k=" << c.k << " bounded=" << c.bounded;
    EXPECT_EQ(r.status, Status::solved) << to_string(c.method);
  }
}

}  // namespace
}  // namespace softgrasp::qp
