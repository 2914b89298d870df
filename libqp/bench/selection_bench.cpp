// Benchmarks of GroupSelector at the grasp-planning size: m = 225 rows
// (75 features x 3), n = 20, 100, 500 candidates, k = 1 and 2. Each
// iteration is a full planning request: update_w + update_e + select(),
// so the Gram products are included. W is compliance-like (smooth kernel of
// the feature-candidate distance on a sphere, see the test support).

#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

#include "softgrasp/qp/group_selection.hpp"

namespace {

using namespace softgrasp::qp;

struct Instance {
  Eigen::MatrixXd w;
  Eigen::VectorXd e;
};

Instance make_instance(Eigen::Index m, Eigen::Index n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  auto sphere = [&] { return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized(); };
  const Eigen::Index nf = m / 3;
  std::vector<Eigen::Vector3d> pf, pc;
  for (Eigen::Index f = 0; f < nf; ++f) pf.push_back(sphere());
  for (Eigen::Index c = 0; c < n; ++c) pc.push_back(sphere());
  Instance in{Eigen::MatrixXd::Zero(m, 3 * n), Eigen::VectorXd::Zero(m)};
  for (Eigen::Index f = 0; f < nf; ++f)
    for (Eigen::Index c = 0; c < n; ++c) {
      Eigen::Matrix3d a;
      for (int i = 0; i < 9; ++i) a(i) = g(rng);
      in.w.block<3, 3>(3 * f, 3 * c) =
          std::exp(-(pf[f] - pc[c]).squaredNorm() / 0.5) * (Eigen::Matrix3d::Identity() + 0.2 * a);
    }
  for (int j = 0; j < 2; ++j) {
    const Eigen::Index c = static_cast<Eigen::Index>(rng() % static_cast<std::uint64_t>(n));
    in.e += in.w.middleCols(3 * c, 3) * Eigen::Vector3d(g(rng), g(rng), g(rng));
  }
  for (Eigen::Index i = 0; i < m; ++i) in.e(i) += 0.01 * g(rng);
  return in;
}

void run(benchmark::State& state, SelectionMethod method) {
  const Eigen::Index m = 225, n = state.range(0);
  const int k = static_cast<int>(state.range(1));
  const Instance in = make_instance(m, n, 77u + static_cast<std::uint64_t>(n));
  SelectionSettings st;
  st.method = method;
  GroupSelector sel({m, n, k}, st);
  std::uint64_t subsets = 0;
  for (auto _ : state) {
    sel.update_w(in.w);
    sel.update_e(in.e);
    const SelectionResult r = sel.select();
    if (r.status != Status::solved) {
      state.SkipWithError("select failed");
      break;
    }
    benchmark::DoNotOptimize(r.objective);
    subsets = r.subsets_evaluated;
  }
  state.counters["n"] = static_cast<double>(n);
  state.counters["k"] = k;
  state.counters["subsets"] = static_cast<double>(subsets);
}

void BM_Select_exact(benchmark::State& s) { run(s, SelectionMethod::kExact); }
void BM_Select_sparse(benchmark::State& s) { run(s, SelectionMethod::kSparse); }
void BM_Select_paper(benchmark::State& s) { run(s, SelectionMethod::kPaper); }

#define SEL_SIZES                                                                                       \
  ->Args({20, 1})->Args({20, 2})->Args({100, 1})->Args({100, 2})->Args({500, 1})->Args({500, 2})->Unit( \
      benchmark::kMicrosecond)
BENCHMARK(BM_Select_exact) SEL_SIZES;
BENCHMARK(BM_Select_sparse) SEL_SIZES;
BENCHMARK(BM_Select_paper) SEL_SIZES;

}  // namespace
