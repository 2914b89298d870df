// Per-cycle kinematics costs of the arm driver (README.md, "Figures"):
// forward kinematics, the Jacobian, and an IK solve from a seed 0.01 rad
// (a typical 1 kHz increment at ~π rad/s is 0.003 rad) and 0.2 rad away per
// joint, over a fixed set of well-conditioned UR5e configurations; and the
// worst cases, beyond reach and next to a singularity; one limiter period.
//
//   kinematics_bench [--benchmark_filter=...]

#include <benchmark/benchmark.h>

#include <array>
#include <cstddef>
#include <random>

#include "softgrasp/kinematics/forward_kinematics.hpp"
#include "softgrasp/kinematics/ik_solver.hpp"
#include "softgrasp/kinematics/joint_motion_limiter.hpp"

namespace {

using namespace softgrasp::kinematics;

constexpr std::size_t kCases = 64;

struct Case {
  JointVector solution;
  JointVector seed;
  Eigen::Vector3d position;
  Eigen::Quaterniond orientation;
};

const ArmModel& model() {
  static const ArmModel m(ur5e_parameters());
  return m;
}

// Configurations away from the damping band (σ_min ≥ ε), seeds `offset` rad off on every joint.
std::array<Case, kCases> make_cases(double offset) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::array<Case, kCases> cases;
  const IkSettings settings;
  Eigen::Matrix<double, 6, 1> w;
  w << Eigen::Vector3d::Constant(settings.position_weight),
      Eigen::Vector3d::Constant(settings.orientation_weight);
  for (Case& c : cases) {
    do {
      for (int i = 0; i < kNumJoints; ++i) c.solution[i] = 2.5 * u(rng);
    } while (Eigen::JacobiSVD<Jacobian>(w.asDiagonal() * jacobian(model(), c.solution)).singularValues()[5] <
             settings.singular_threshold);
    for (int i = 0; i < kNumJoints; ++i) c.seed[i] = c.solution[i] + (u(rng) < 0.0 ? -offset : offset);
    const Eigen::Isometry3d t = forward(model(), c.solution);
    c.position = t.translation();
    c.orientation = Eigen::Quaterniond(t.linear());
  }
  return cases;
}

void BM_Forward(benchmark::State& state) {
  const auto cases = make_cases(0.0);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(forward(model(), cases[k++ % kCases].solution));
  }
}
BENCHMARK(BM_Forward);

void BM_Jacobian(benchmark::State& state) {
  const auto cases = make_cases(0.0);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(jacobian(model(), cases[k++ % kCases].solution));
  }
}
BENCHMARK(BM_Jacobian);

// Arg: seed offset in mrad.
void BM_IkSolve(benchmark::State& state) {
  const auto cases = make_cases(static_cast<double>(state.range(0)) * 1e-3);
  IkSolver ik(model());
  std::size_t k = 0;
  double iterations = 0.0;
  for (auto _ : state) {
    const Case& c = cases[k++ % kCases];
    const IkResult r = ik.solve(c.position, c.orientation, c.seed);
    benchmark::DoNotOptimize(r);
    iterations += r.iterations;
  }
  state.counters["iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_IkSolve)->Arg(10)->Arg(200);

// The worst cases of one call: a target beyond reach (runs to the cap or
// stalls), and a per-cycle move 0.23° from the wrist singularity (inside
// the damping band: the eigen-decomposition path).
void BM_IkSolveBeyondReach(benchmark::State& state) {
  IkSolver ik(model());
  JointVector seed;
  seed << 0.3, -1.2, 1.5, -0.8, 1.1, 0.4;
  const Eigen::Quaterniond orientation(forward(model(), seed).linear());
  double iterations = 0.0;
  for (auto _ : state) {
    const IkResult r = ik.solve(Eigen::Vector3d(1.5, 0.8, 0.5), orientation, seed);
    benchmark::DoNotOptimize(r);
    iterations += r.iterations;
  }
  state.counters["iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_IkSolveBeyondReach);

void BM_IkSolveNearWristSingularity(benchmark::State& state) {
  IkSolver ik(model());
  JointVector solution;
  solution << 0.4, -1.3, 1.2, -0.6, 0.004, 0.7;
  const JointVector seed = solution + JointVector::Constant(0.01);
  const Eigen::Isometry3d t = forward(model(), solution);
  const Eigen::Quaterniond orientation(t.linear());
  double iterations = 0.0;
  for (auto _ : state) {
    const IkResult r = ik.solve(t.translation(), orientation, seed);
    benchmark::DoNotOptimize(r);
    iterations += r.iterations;
  }
  state.counters["iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_IkSolveNearWristSingularity);

void BM_LimiterStep(benchmark::State& state) {
  const JointMotionLimiter limiter(model());
  JointSetpoint s;
  const JointVector target = JointVector::Constant(1.0);
  for (auto _ : state) {
    const LimitedStep step = limiter.step(s, target, 1e-3);
    benchmark::DoNotOptimize(step);
    s = step.next.position_rad[0] == target[0] ? JointSetpoint{} : step.next;
  }
}
BENCHMARK(BM_LimiterStep);

}  // namespace
