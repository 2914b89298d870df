// ActiveSetSolver against a brute-force reference (every active set of a
// tiny problem, qp_test_support.hpp), and against closed-form solutions.

#include <fmt/core.h>
#include <gtest/gtest.h>

#include "qp_test_support.hpp"
#include "softgrasp/qp/active_set_solver.hpp"
#include "softgrasp/qp/kkt_check.hpp"

namespace softgrasp::qp {
namespace {

TEST(ActiveSetReference, AgreesWithBruteForceOnTinyProblems) {
  int feasible = 0, infeasible = 0, compared = 0;
  double worst_obj = 0.0, worst_x = 0.0;
  for (int seed = 0; seed < 600; ++seed) {
    testing::Rng rng(static_cast<std::uint64_t>(seed) * 31337u + 5u);
    const Eigen::Index n = 1 + seed % 4;
    const Eigen::Index mi = static_cast<Eigen::Index>(testing::uniform(rng, 0.0, 4.0));
    const Eigen::Index me = static_cast<Eigen::Index>(testing::uniform(rng, 0.0, 1.99));
    const int pick = seed % 5;
    const auto family = pick == 3   ? testing::Family::infeasible
                        : pick == 4 ? testing::Family::degenerate
                                    : testing::Family::feasible_pd;
    auto g = testing::generate(
        family, n, family == testing::Family::infeasible ? std::max<Eigen::Index>(mi, 1) : mi, me, rng);
    QpProblem& p = g.problem;
    if (p.q.rows() + p.a_ineq.rows() > 8) continue;  // 3^8 active sets at most
    // Random shifts make some of the "feasible" problems infeasible too.
    if (seed % 7 == 0 && p.a_ineq.rows() > 0)
      p.lower_ineq(0) = p.upper_ineq(0) = p.a_ineq.row(0).dot(g.x_feasible) + 5.0;
    for (Eigen::Index j = 0; j < p.a_ineq.rows(); ++j)
      if (p.lower_ineq(j) > p.upper_ineq(j)) p.lower_ineq(j) = p.upper_ineq(j);
    const testing::BruteForceResult ref = testing::brute_force(p);
    ActiveSetSolver solver(p);
    const SolveResult r = solver.solve();
    const std::string label =
        fmt::format("seed {} n={} mi={} me={}", seed, n, p.a_ineq.rows(), p.a_eq.rows());
    if (!ref.feasible) {
      ++infeasible;
      EXPECT_EQ(r.status, Status::primal_infeasible) << label << " " << r.message;
      continue;
    }
    ++feasible;
    ASSERT_EQ(r.status, Status::solved) << label << " " << r.message;
    ++compared;
    const double dobj = std::abs(r.objective - ref.objective) / (1.0 + std::abs(ref.objective));
    const double dx =
        (solver.x() - ref.x).lpNorm<Eigen::Infinity>() / (1.0 + ref.x.lpNorm<Eigen::Infinity>());
    worst_obj = std::max(worst_obj, dobj);
    worst_x = std::max(worst_x, dx);
    EXPECT_LT(dobj, 1e-8) << label;
    EXPECT_LT(dx, 1e-6) << label;  // Q is positive definite: x is unique
  }
  fmt::print(
      "[libqp] brute force: {} feasible compared ({} infeasible agreed); worst rel objective {:.2e}, x "
      "{:.2e}\n",
      compared, infeasible, worst_obj, worst_x);
  EXPECT_GT(feasible, 200);
  EXPECT_GT(infeasible, 30);
}

TEST(ActiveSetReference, UnconstrainedAndBoxClosedForm) {
  // min 1/2 ||x||^2 - a^T x on [l, u]: x = clip(a, l, u), y = x - a.
  QpProblem p = QpProblem::zeros({5, 0, 0});
  p.q.setIdentity();
  Eigen::VectorXd a(5);
  a << 3.0, -2.0, 0.5, 0.0, 10.0;
  p.c = -a;
  p.lower << -1.0, -1.0, -1.0, -kInf, -kInf;
  p.upper << 1.0, 1.0, 1.0, kInf, 4.0;
  ActiveSetSolver solver(p);
  const SolveResult r = solver.solve();
  ASSERT_EQ(r.status, Status::solved);
  Eigen::VectorXd expect(5);
  expect << 1.0, -1.0, 0.5, 0.0, 4.0;
  EXPECT_LT((solver.x() - expect).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_LT((solver.y_box() - (a - expect)).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_EQ(solver.active_box()[0], ActiveState::upper);
  EXPECT_EQ(solver.active_box()[1], ActiveState::lower);
  EXPECT_EQ(solver.active_box()[2], ActiveState::inactive);
  EXPECT_EQ(solver.active_box()[4], ActiveState::upper);
  EXPECT_EQ(r.active_count, 3);
}

TEST(ActiveSetReference, EqualityConstrainedClosedForm) {
  // min 1/2 ||x||^2 s.t. sum x = 1 -> x = 1/n, y = -1/n.
  const Eigen::Index n = 7;
  QpProblem p = QpProblem::zeros({n, 0, 1});
  p.q.setIdentity();
  p.a_eq.setOnes();
  p.b_eq << 1.0;
  ActiveSetSolver solver(p);
  ASSERT_EQ(solver.solve().status, Status::solved);
  EXPECT_LT((solver.x().array() - 1.0 / n).abs().maxCoeff(), 1e-14);
  EXPECT_NEAR(solver.y_eq()(0), -1.0 / n, 1e-14);
}

TEST(ActiveSetReference, LinearProgramVertex) {
  // max x + y s.t. x + 2y <= 4, 3x + y <= 6, x, y >= 0 -> (1.6, 1.2).
  QpProblem p = QpProblem::zeros({2, 2, 0});
  p.c << -1.0, -1.0;
  p.lower << 0.0, 0.0;
  p.a_ineq << 1.0, 2.0, 3.0, 1.0;
  p.upper_ineq << 4.0, 6.0;
  ActiveSetSolver solver(p);
  const SolveResult r = solver.solve();
  ASSERT_EQ(r.status, Status::solved) << r.message;
  EXPECT_TRUE(r.regularized);
  EXPECT_NEAR(solver.x()(0), 1.6, 1e-9);
  EXPECT_NEAR(solver.x()(1), 1.2, 1e-9);
  EXPECT_NEAR(r.objective, -2.8, 1e-9);
  const KktReport k = check_kkt(p, solver.x(), solver.y_box(), solver.y_ineq(), solver.y_eq());
  EXPECT_TRUE(k.ok(1e-9));
}

}  // namespace
}  // namespace softgrasp::qp
