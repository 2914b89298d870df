// Benchmarks of ActiveSetSolver on random dense QPs (box-constrained and
// with general two-sided inequalities), cold vs warm start.
//
//   cold       : Q re-entered (update_q, so Q is refactorised) and solved
//                from an empty working set: the full per-step cost when Q
//                changes every control step.
//   cold_cached: only c changes; the Cholesky factor of Q is reused, the
//                working set starts empty.
//   warm       : c moves by 1 % between solves; factor and working set reused.
//
// Counters: n, m (general rows), active (final working-set size),
// iters (active-set changes per solve).

#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <random>

#include "softgrasp/qp/active_set_solver.hpp"

namespace {

using softgrasp::qp::ActiveSetSolver;
using softgrasp::qp::kInf;
using softgrasp::qp::QpProblem;
using softgrasp::qp::Settings;
using softgrasp::qp::Status;

Eigen::MatrixXd gaussian(Eigen::Index r, Eigen::Index c, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd m(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) m(i, j) = g(rng);
  return m;
}

// Q = M^T M / n + 0.1 I (condition number ~ 40), c ~ N(0, 1): about half of
// the box bounds [-1, 1] end up active. General rows: A ~ N(0, 1/n) (m = n),
// two-sided bounds A x0 -+ U(0.1, 1) around a random point x0 of the box.
QpProblem make_problem(Eigen::Index n, bool general, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const Eigen::Index m = general ? n : 0;
  QpProblem p = QpProblem::zeros({n, m, 0});
  const Eigen::MatrixXd mm = gaussian(n, n, rng);
  p.q = mm.transpose() * mm / static_cast<double>(n) + 0.1 * Eigen::MatrixXd::Identity(n, n);
  p.q = (0.5 * (p.q + p.q.transpose())).eval();
  p.c = gaussian(n, 1, rng);
  p.lower.setConstant(-1.0);
  p.upper.setConstant(1.0);
  if (general) {
    p.a_ineq = gaussian(m, n, rng) / std::sqrt(static_cast<double>(n));
    std::uniform_real_distribution<double> u(0.1, 1.0), box(-0.5, 0.5);
    Eigen::VectorXd x0(n);
    for (Eigen::Index i = 0; i < n; ++i) x0(i) = box(rng);
    const Eigen::VectorXd ax = p.a_ineq * x0;
    for (Eigen::Index j = 0; j < m; ++j) {
      p.lower_ineq(j) = ax(j) - u(rng);
      p.upper_ineq(j) = ax(j) + u(rng);
    }
  }
  return p;
}

enum class Mode { cold, cold_cached, warm };

void run(benchmark::State& state, bool general, Mode mode) {
  const Eigen::Index n = state.range(0);
  const QpProblem p = make_problem(n, general, 1234u + static_cast<std::uint64_t>(n));
  Settings s;
  s.warm_start = mode == Mode::warm;
  ActiveSetSolver solver(p, s);
  std::mt19937_64 rng(99);
  // Two nearby linear terms to alternate between, so that every solve has work.
  const Eigen::VectorXd c1 = p.c;
  const Eigen::VectorXd c2 = p.c + (mode == Mode::warm ? 0.01 : 0.3) * gaussian(n, 1, rng);
  if (solver.solve().status != Status::solved) state.SkipWithError("reference solve failed");
  double iters = 0.0, active = 0.0;
  long solves = 0;
  bool flip = false;
  for (auto _ : state) {
    flip = !flip;
    if (mode == Mode::cold) solver.update_q(p.q);
    solver.update_c(flip ? c2 : c1);
    const auto r = solver.solve();
    benchmark::DoNotOptimize(r.objective);
    if (r.status != Status::solved) {
      state.SkipWithError("solve failed");
      break;
    }
    iters += r.iterations;
    active += r.active_count;
    ++solves;
  }
  state.counters["n"] = static_cast<double>(n);
  state.counters["m"] = static_cast<double>(p.a_ineq.rows());
  state.counters["iters"] = solves > 0 ? iters / static_cast<double>(solves) : 0.0;
  state.counters["active"] = solves > 0 ? active / static_cast<double>(solves) : 0.0;
}

void BM_QpBox_cold(benchmark::State& s) { run(s, false, Mode::cold); }
void BM_QpBox_cold_cached(benchmark::State& s) { run(s, false, Mode::cold_cached); }
void BM_QpBox_warm(benchmark::State& s) { run(s, false, Mode::warm); }
void BM_QpIneq_cold(benchmark::State& s) { run(s, true, Mode::cold); }
void BM_QpIneq_cold_cached(benchmark::State& s) { run(s, true, Mode::cold_cached); }
void BM_QpIneq_warm(benchmark::State& s) { run(s, true, Mode::warm); }

#define QP_SIZES ->Arg(6)->Arg(20)->Arg(60)->Arg(200)->Arg(600)->Unit(benchmark::kMicrosecond)
BENCHMARK(BM_QpBox_cold) QP_SIZES;
BENCHMARK(BM_QpBox_cold_cached) QP_SIZES;
BENCHMARK(BM_QpBox_warm) QP_SIZES;
BENCHMARK(BM_QpIneq_cold) QP_SIZES;
BENCHMARK(BM_QpIneq_cold_cached) QP_SIZES;
BENCHMARK(BM_QpIneq_warm) QP_SIZES;

}  // namespace
