// KKT verification of ActiveSetSolver on thousands of random problems of
// every family (feasible, semidefinite, LP, degenerate, redundant
// equalities, infeasible, unbounded), at sizes 2 .. 60. Every solution is
// checked independently against the problem data (kkt_check.hpp); every
// infeasibility or unboundedness verdict must come with a valid certificate.

#include <fmt/core.h>
#include <gtest/gtest.h>

#include <array>
#include <map>

#include "qp_test_support.hpp"
#include "softgrasp/qp/active_set_solver.hpp"
#include "softgrasp/qp/kkt_check.hpp"

namespace softgrasp::qp {
namespace {

using testing::Family;

constexpr double kKktTol = 1e-7;
constexpr double kCertTol = 1e-7;

struct Tally {
  int problems = 0;
  int iterations = 0;
  std::map<Status, int> statuses;
};

std::string_view family_name(Family f) {
  switch (f) {
    case Family::feasible_pd:
      return "feasible_pd";
    case Family::feasible_psd:
      return "feasible_psd";
    case Family::degenerate:
      return "degenerate";
    case Family::redundant_eq:
      return "redundant_eq";
    case Family::infeasible:
      return "infeasible";
    case Family::unbounded:
      return "unbounded";
    case Family::lp_box:
      return "lp_box";
  }
  return "?";
}

// Solves one generated problem and checks the verdict and its evidence.
void check_one(Family family, const testing::Generated& g, Tally& tally, const std::string& label) {
  const QpProblem& p = g.problem;
  ActiveSetSolver solver(p);
  const SolveResult r = solver.solve();
  ++tally.problems;
  tally.iterations += r.iterations;
  ++tally.statuses[r.status];
  const bool expect_infeasible = family == Family::infeasible;
  const bool expect_unbounded = family == Family::unbounded;
  if (expect_infeasible) {
    ASSERT_EQ(r.status, Status::primal_infeasible) << label << ": " << r.message;
    const InfeasibilityReport cert =
        check_primal_infeasibility(p, solver.y_box(), solver.y_ineq(), solver.y_eq());
    EXPECT_TRUE(cert.ok(kCertTol)) << label << " ct_y=" << cert.ct_y << " support=" << cert.support
                                   << " inf_bound=" << cert.uses_infinite_bound;
    return;
  }
  if (expect_unbounded) {
    ASSERT_EQ(r.status, Status::dual_infeasible) << label << ": " << r.message;
    const UnboundednessReport cert = check_dual_infeasibility(p, solver.x());
    EXPECT_TRUE(cert.ok(kCertTol)) << label << " qd=" << cert.qd << " cd=" << cert.cd
                                   << " cone=" << cert.cone;
    return;
  }
  ASSERT_EQ(r.status, Status::solved) << label << ": " << r.message << " (primal " << r.primal_residual
                                      << ", dual " << r.dual_residual << ")";
  const KktReport k = check_kkt(p, solver.x(), solver.y_box(), solver.y_ineq(), solver.y_eq());
  EXPECT_TRUE(k.ok(kKktTol)) << label << " stationarity=" << k.stationarity
                             << " primal=" << k.primal_feasibility << " dual=" << k.dual_feasibility
                             << " compl=" << k.complementarity;
  EXPECT_NEAR(r.objective, p.objective(solver.x()), 1e-9 * (1.0 + std::abs(r.objective))) << label;
}

void run_family(Family family, int seeds_per_size, Tally& tally) {
  const std::array<Eigen::Index, 8> sizes{2, 3, 5, 8, 13, 20, 35, 60};
  for (const Eigen::Index n : sizes) {
    for (int seed = 0; seed < seeds_per_size; ++seed) {
      testing::Rng rng(static_cast<std::uint64_t>(1000003 * n + 7919 * seed + static_cast<int>(family)));
      const Eigen::Index mi =
          static_cast<Eigen::Index>(testing::uniform(rng, 0.0, 1.5 * static_cast<double>(n)));
      const Eigen::Index me =
          static_cast<Eigen::Index>(testing::uniform(rng, 0.0, 0.5 * static_cast<double>(n)));
      const auto g =
          testing::generate(family, n, family == Family::infeasible ? std::max<Eigen::Index>(mi, 1) : mi,
                            family == Family::redundant_eq ? std::max<Eigen::Index>(me, 1) : me, rng);
      const std::string label = fmt::format("{} n={} mi={} me={} seed={}", family_name(family), n,
                                            g.problem.a_ineq.rows(), g.problem.a_eq.rows(), seed);
      check_one(family, g, tally, label);
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
}

void report(Family family, const Tally& t) {
  std::string s = fmt::format("[libqp] {}: {} problems, mean {:.1f} iterations;", family_name(family),
                              t.problems, static_cast<double>(t.iterations) / std::max(t.problems, 1));
  for (const auto& [status, count] : t.statuses) s += fmt::format(" {}={}", to_string(status), count);
  fmt::print("{}\n", s);
}

class KktFamily : public ::testing::TestWithParam<Family> {};

TEST_P(KktFamily, RandomProblemsSatisfyKktOrCertificate) {
  Tally tally;
  run_family(GetParam(), 60, tally);
  report(GetParam(), tally);
}

INSTANTIATE_TEST_SUITE_P(AllFamilies, KktFamily,
                         ::testing::Values(Family::feasible_pd, Family::feasible_psd, Family::degenerate,
                                           Family::redundant_eq, Family::infeasible, Family::unbounded,
                                           Family::lp_box),
                         [](const ::testing::TestParamInfo<Family>& param_info) {
                           return std::string(family_name(param_info.param));
                         });

// Box-only problems take the primal-dual fast path (with Goldfarb-Idnani as
// fallback): the same KKT checks, plus agreement with Goldfarb-Idnani alone.
TEST(KktBoxOnly, FastPathSatisfiesKktAndAgreesWithDualActiveSet) {
  int problems = 0, fast = 0, iterations = 0;
  for (const Eigen::Index n : {1, 2, 3, 5, 8, 13, 20, 35, 60, 100}) {
    for (int seed = 0; seed < 60; ++seed) {
      testing::Rng rng(static_cast<std::uint64_t>(n) * 7777u + static_cast<std::uint64_t>(seed));
      const auto family = seed % 3 == 2 ? Family::degenerate : Family::feasible_pd;
      auto g = testing::generate(family, n, 0, 0, rng);
      QpProblem& p = g.problem;
      // The degenerate family adds general rows; keep only its box part and
      // put the unconstrained minimiser on many bounds (zero multipliers).
      p.a_ineq.resize(0, n);
      p.lower_ineq.resize(0);
      p.upper_ineq.resize(0);
      if (family == Family::degenerate) p.c = -(p.q * p.upper.cwiseMin(1e3));
      ActiveSetSolver solver(p);
      Settings gi_only;
      gi_only.box_fast_path = false;
      ActiveSetSolver reference(p, gi_only);
      const SolveResult r = solver.solve(), ref = reference.solve();
      const std::string label = fmt::format("box-only n={} seed={}", n, seed);
      ASSERT_EQ(r.status, Status::solved) << label << " " << r.message;
      ASSERT_EQ(ref.status, Status::solved) << label << " " << ref.message;
      const KktReport k = check_kkt(p, solver.x(), solver.y_box(), solver.y_ineq(), solver.y_eq());
      EXPECT_TRUE(k.ok(kKktTol)) << label << " stationarity=" << k.stationarity
                                 << " primal=" << k.primal_feasibility << " dual=" << k.dual_feasibility
                                 << " compl=" << k.complementarity;
      EXPECT_LT((solver.x() - reference.x()).lpNorm<Eigen::Infinity>(),
                1e-7 * (1.0 + reference.x().lpNorm<Eigen::Infinity>()))
          << label;
      ++problems;
      fast += r.box_path;
      iterations += r.iterations;
    }
  }
  fmt::print(
      "[libqp] box-only: {} problems, {} by the primal-dual path (mean {:.1f} iterations), rest by "
      "fallback\n",
      problems, fast, static_cast<double>(iterations) / problems);
  EXPECT_GT(fast * 10, problems * 9);
}

}  // namespace
}  // namespace softgrasp::qp
