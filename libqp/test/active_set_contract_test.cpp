// The real-time contract of ActiveSetSolver: invalid input is a status with
// a message (never a crash or a loop), limits are honoured, warm starts
// agree with cold starts, and update_*/solve allocate nothing.

#include <fmt/core.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include "qp_test_support.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/qp/active_set_solver.hpp"
#include "softgrasp/qp/kkt_check.hpp"
#include "softgrasp/test_support/alloc_counter.hpp"

namespace softgrasp::qp {
namespace {

using ::testing::HasSubstr;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

QpProblem small_problem() {
  testing::Rng rng(42);
  return testing::generate(testing::Family::feasible_pd, 6, 4, 2, rng).problem;
}

TEST(ActiveSetContract, SetupRejectsBadDimensions) {
  EXPECT_THROW(ActiveSetSolver(QpDimensions{0, 0, 0}), core::InputError);
  EXPECT_THROW(ActiveSetSolver(QpDimensions{3, -1, 0}), core::InputError);
  ActiveSetSolver unset;
  EXPECT_EQ(unset.solve().status, Status::invalid_input);
}

TEST(ActiveSetContract, InvalidDataIsReportedWithAMessage) {
  const QpProblem good = small_problem();
  struct Case {
    const char* name;
    std::function<void(QpProblem&)> spoil;
    const char* expect;
  };
  const std::vector<Case> cases = {
      {"NaN in Q", [](QpProblem& p) { p.q(1, 2) = p.q(2, 1) = kNaN; }, "Q(2, 1) is not finite"},
      {"Inf in Q", [](QpProblem& p) { p.q(0, 0) = kInf; }, "Q(0, 0) is not finite"},
      {"asymmetric Q", [](QpProblem& p) { p.q(0, 1) += 1.0; }, "not symmetric"},
      {"indefinite Q", [](QpProblem& p) { p.q -= 10.0 * Eigen::MatrixXd::Identity(6, 6); },
       "positive semidefinite"},
      {"NaN in c", [](QpProblem& p) { p.c(3) = kNaN; }, "c(3) is not finite"},
      {"Inf in c", [](QpProblem& p) { p.c(0) = -kInf; }, "c(0) is not finite"},
      {"NaN in A", [](QpProblem& p) { p.a_ineq(1, 1) = kNaN; }, "A_ineq(1, 1) is not finite"},
      {"Inf in A_eq", [](QpProblem& p) { p.a_eq(0, 4) = kInf; }, "A_eq(0, 4) is not finite"},
      {"NaN in b_eq", [](QpProblem& p) { p.b_eq(1) = kNaN; }, "b_eq(1) is not finite"},
      {"NaN bound", [](QpProblem& p) { p.lower(2) = kNaN; }, "box bound 2 is NaN"},
      {"l > u box", [](QpProblem& p) { p.lower(1) = p.upper(1) + 1.0; }, "box bounds of row 1 are empty"},
      {"l > u ineq", [](QpProblem& p) { p.lower_ineq(0) = 1.0, p.upper_ineq(0) = 0.0; },
       "inequality bounds of row 0"},
      {"lower = +inf", [](QpProblem& p) { p.lower(0) = kInf, p.upper(0) = kInf; },
       "box bounds of row 0 are empty"},
      {"wrong c size",
       [](QpProblem& p) {
         p.c.resize(5);
         p.c.setZero();
       },
       "c must have n = 6 entries"},
      {"wrong A size",
       [](QpProblem& p) {
         p.a_ineq.resize(4, 5);
         p.a_ineq.setZero();
       },
       "A_ineq must be"},
      {"wrong Q size",
       [](QpProblem& p) {
         p.q.resize(6, 5);
         p.q.setZero();
       },
       "Q must be n x n"},
  };
  ActiveSetSolver solver(good.dimensions());
  for (const Case& c : cases) {
    QpProblem bad = good;
    c.spoil(bad);
    ASSERT_TRUE(solver.update(good)) << c.name;
    ASSERT_EQ(solver.solve().status, Status::solved) << c.name;
    // An indefinite Q is only found when solve() factorises it.
    EXPECT_EQ(solver.update(bad), std::string_view(c.name) == "indefinite Q") << c.name;
    const SolveResult r = solver.solve();
    EXPECT_EQ(r.status, Status::invalid_input) << c.name;
    EXPECT_THAT(std::string(r.message), HasSubstr(c.expect)) << c.name;
    // Recovers as soon as good data is given again.
    EXPECT_TRUE(solver.update(good)) << c.name;
    EXPECT_EQ(solver.solve().status, Status::solved) << c.name;
  }
  EXPECT_THAT(std::string(to_string(Status::invalid_input)), "invalid_input");
}

TEST(ActiveSetContract, IndefiniteQAcceptedByUpdateButRejectedBySolve) {
  QpProblem p = small_problem();
  p.q(0, 0) = -1.0;
  ActiveSetSolver solver(p.dimensions());
  solver.update(p);
  const SolveResult r = solver.solve();
  EXPECT_EQ(r.status, Status::invalid_input);
  EXPECT_THAT(std::string(r.message), HasSubstr("not positive semidefinite"));
}

TEST(ActiveSetContract, IterationAndTimeLimits) {
  testing::Rng rng(7);
  const auto g = testing::generate(testing::Family::feasible_pd, 60, 80, 5, rng);
  Settings s;
  s.max_iterations = 3;
  ActiveSetSolver solver(g.problem, s);
  SolveResult r = solver.solve();
  EXPECT_EQ(r.status, Status::max_iterations);
  EXPECT_EQ(r.iterations, 4);
  s.max_iterations = 0;
  s.time_limit = 1e-9;
  solver.update_settings(s);
  r = solver.solve();
  EXPECT_EQ(r.status, Status::time_limit);
  s.time_limit = 0.0;
  solver.update_settings(s);
  EXPECT_EQ(solver.solve().status, Status::solved);
}

TEST(ActiveSetContract, WarmStartAgreesWithColdStartAndSavesIterations) {
  int cold_total = 0, warm_total = 0, cases = 0;
  for (int seed = 0; seed < 60; ++seed) {
    testing::Rng rng(static_cast<std::uint64_t>(seed) + 900u);
    const Eigen::Index n = 10 + seed % 40;
    const bool psd = seed % 3 == 0;
    auto g = testing::generate(psd ? testing::Family::feasible_psd : testing::Family::feasible_pd, n, n,
                               n / 5, rng);
    Settings cold_settings;
    cold_settings.warm_start = false;
    ActiveSetSolver warm(g.problem), cold(g.problem, cold_settings);
    ASSERT_EQ(warm.solve().status, Status::solved);
    // A control-loop-like sequence: c and bounds drift a little each step.
    for (int step = 0; step < 5; ++step) {
      g.problem.c += 0.05 * testing::gaussian_vector(n, rng);
      g.problem.upper.array() += 0.01;
      warm.update_c(g.problem.c);
      warm.update_bounds(g.problem.lower, g.problem.upper);
      cold.update_c(g.problem.c);
      cold.update_bounds(g.problem.lower, g.problem.upper);
      const SolveResult rw = warm.solve(), rc = cold.solve();
      ASSERT_EQ(rw.status, Status::solved) << seed;
      ASSERT_EQ(rc.status, Status::solved) << seed;
      EXPECT_NEAR(rw.objective, rc.objective, 1e-8 * (1.0 + std::abs(rc.objective))) << seed;
      if (!psd) {
        EXPECT_LT((warm.x() - cold.x()).lpNorm<Eigen::Infinity>(), 1e-6) << seed;
      }
      const KktReport k = check_kkt(g.problem, warm.x(), warm.y_box(), warm.y_ineq(), warm.y_eq());
      EXPECT_TRUE(k.ok(1e-7)) << seed;
      warm_total += rw.iterations;
      cold_total += rc.iterations;
      ++cases;
    }
  }
  fmt::print("[libqp] warm start: mean iterations {:.1f} warm vs {:.1f} cold over {} re-solves\n",
             static_cast<double>(warm_total) / cases, static_cast<double>(cold_total) / cases, cases);
  EXPECT_LT(warm_total * 2, cold_total);
}

TEST(ActiveSetContract, ExplicitWarmStartSeed) {
  testing::Rng rng(3);
  const auto g = testing::generate(testing::Family::feasible_pd, 30, 20, 3, rng);
  ActiveSetSolver a(g.problem);
  ASSERT_EQ(a.solve().status, Status::solved);
  ActiveSetSolver b(g.problem);
  ASSERT_TRUE(b.set_warm_start(a.active_box(), a.active_ineq()));
  const SolveResult rb = b.solve();
  ASSERT_EQ(rb.status, Status::solved);
  EXPECT_EQ(rb.iterations, 0);  // the seed is the optimal active set: nothing to add or drop
  EXPECT_LT((a.x() - b.x()).lpNorm<Eigen::Infinity>(), 1e-9);
  std::vector<ActiveState> wrong(3);
  EXPECT_FALSE(b.set_warm_start(wrong, a.active_ineq()));
}

// Every data update and every solve after setup allocates nothing, at every
// size and on every path (factorisation, warm start, semidefinite
// proximal iterations, infeasible and unbounded exits, invalid input).
TEST(ActiveSetContract, UpdatesAndSolvesDoNotAllocate) {
  for (const Eigen::Index n : {6, 60, 200, 600}) {
    for (const auto family : {testing::Family::feasible_pd, testing::Family::feasible_psd,
                              testing::Family::infeasible, testing::Family::unbounded}) {
      if (n == 600 && family != testing::Family::feasible_pd) continue;  // keeps the test short
      testing::Rng rng(static_cast<std::uint64_t>(n) * 13u + static_cast<std::uint64_t>(family));
      const Eigen::Index mi = n <= 60 ? n : n / 20;
      auto g = testing::generate(family, n, mi, 2, rng);
      const QpProblem& p = g.problem;
      ActiveSetSolver solver(p.dimensions());
      Eigen::VectorXd c2 = p.c + 0.01 * testing::gaussian_vector(n, rng);
      QpProblem bad = p;
      bad.c(0) = kNaN;
      softgrasp::test_support::AllocationCounter counter;
      solver.update(p);
      const Status s1 = solver.solve().status;
      solver.update_c(c2);
      const Status s2 = solver.solve().status;  // warm start
      solver.update_q(p.q);
      const Status s3 = solver.solve().status;  // refactorisation
      solver.update_c(bad.c);
      const Status s4 = solver.solve().status;
      EXPECT_EQ(counter.allocations(), 0u) << "n=" << n << " family=" << static_cast<int>(family);
      EXPECT_EQ(s4, Status::invalid_input);
      const Status expect = family == testing::Family::infeasible  ? Status::primal_infeasible
                            : family == testing::Family::unbounded ? Status::dual_infeasible
                                                                   : Status::solved;
      EXPECT_EQ(s1, expect) << n;
      EXPECT_EQ(s2, expect) << n;
      EXPECT_EQ(s3, expect) << n;
    }
  }
  // The box-only fast path (no general rows) allocates nothing either.
  for (const Eigen::Index n : {6, 60, 600}) {
    testing::Rng rng(static_cast<std::uint64_t>(n));
    auto g = testing::generate(testing::Family::feasible_pd, n, 0, 0, rng);
    ActiveSetSolver solver(g.problem.dimensions());
    const Eigen::VectorXd c2 = g.problem.c * 1.01;
    softgrasp::test_support::AllocationCounter counter;
    solver.update(g.problem);
    const SolveResult r1 = solver.solve();
    solver.update_c(c2);
    const SolveResult r2 = solver.solve();
    EXPECT_EQ(counter.allocations(), 0u) << n;
    EXPECT_EQ(r1.status, Status::solved);
    EXPECT_EQ(r2.status, Status::solved);
  }
}

}  // namespace
}  // namespace softgrasp::qp
