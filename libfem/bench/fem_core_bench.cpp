// Benchmarks of the FEM core on one core: assembly (corotational update),
// numeric factorisation (CHOLMOD supernodal, with its flop count), the 3·n_g
// compliance solves, W/J, and the whole control-step kernel, on the shipped
// scenes and on box meshes of increasing size. Figures: docs/bench/libfem.md.
//
//   chrt -f 50 taskset -c 1 build/release/libfem/libfem_bench --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true --benchmark_counters_tabular=true
//       --benchmark_min_time=0.3
//
// (SCHED_FIFO on one pinned core, as the daemon's loop thread runs; the
// shared VM is noisy otherwise.)
//
// Counters: dofs, tets, nnz_L, supernodes, flops (per iteration; reported
// as a rate = achieved FLOP/s).

#include <benchmark/benchmark.h>
#include <cholmod.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "softgrasp/fem/compliance.hpp"
#include "softgrasp/fem/fem_step.hpp"
#include "softgrasp/fem/mesh_generators.hpp"
#include "softgrasp/fem/mesh_io.hpp"
#include "softgrasp/fem/surface.hpp"

namespace softgrasp::fem {
namespace {

constexpr int kCandidates = 20;
constexpr int kFeatures = 75;

struct CaseSpec {
  std::string name;
  std::string mesh_file;  // relative to config/scenes, or empty for a box
  std::string fixed_group;
  int nx = 0, ny = 0, nz = 0;
  Ordering ordering = Ordering::kAuto;
  NumericFactorization numeric = NumericFactorization::kSoftgrasp;
  int grasps = kCandidates;
  bool full_response = true;
};

struct Fixture {
  std::unique_ptr<Model> model;
  std::unique_ptr<Workspace> ws;
  std::unique_ptr<Compliance> compliance;
};

TetMesh load_mesh(const CaseSpec& spec, std::vector<Index>& fixed) {
  if (spec.mesh_file.empty()) {
    const double h = 0.01;
    TetMesh mesh = make_box_mesh(spec.nx, spec.ny, spec.nz, h * spec.nx, h * spec.ny, h * spec.nz);
    fixed = mesh.node_groups.at("zmin");
    return mesh;
  }
  TetMesh mesh =
      read_mesh(std::filesystem::path(SOFTGRASP_SOURCE_DIR) / "config" / "scenes" / spec.mesh_file);
  fixed = mesh.node_groups.at(spec.fixed_group);
  return mesh;
}

Fixture& fixture(const CaseSpec& spec) {
  static std::map<std::string, Fixture> cache;
  const std::string key = spec.name + "/" + std::to_string(static_cast<int>(spec.ordering)) + "/" +
                          std::to_string(static_cast<int>(spec.numeric)) + "/" + std::to_string(spec.grasps) +
                          "/" + std::to_string(static_cast<int>(spec.full_response));
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  std::vector<Index> fixed;
  TetMesh mesh = load_mesh(spec, fixed);
  MaterialParams material;  // corotational, E = 100 kPa, ν = 0.3 (the scenes')
  Fixture f;
  f.model = std::make_unique<Model>(std::move(mesh), material, fixed, ModelOptions{spec.ordering});
  const Model& model = *f.model;
  f.ws = std::make_unique<Workspace>(model, CholmodOptions{true, spec.numeric});
  // Candidates and features: farthest-point samples of the free surface nodes.
  const SurfaceMesh surface = extract_surface(model.mesh());
  std::vector<Index> pool;
  for (Index n : surface.nodes) {
    if (!model.is_constrained(n)) pool.push_back(n);
  }
  const std::vector<Index> cand = farthest_point_sampling(model.mesh().nodes, pool, kCandidates);
  std::vector<Index> rest_pool;
  for (Index n : pool) {
    if (std::find(cand.begin(), cand.end(), n) == cand.end()) rest_pool.push_back(n);
  }
  const std::vector<Index> feat = farthest_point_sampling(model.mesh().nodes, rest_pool, kFeatures);
  std::vector<ConstraintPoint> grasps;
  std::vector<ConstraintPoint> features;
  for (std::size_t k = 0; k < static_cast<std::size_t>(spec.grasps); ++k)
    grasps.push_back(ConstraintPoint::at_node(cand[k]));
  for (Index n : feat) features.push_back(ConstraintPoint::at_node(n));
  f.compliance =
      std::make_unique<Compliance>(model, *f.ws, features, grasps, ComplianceOptions{spec.full_response});
  // A deformed state: lift the first grasp point by 5 × 4 mm through eq. 9.
  Eigen::VectorXd dd = Eigen::VectorXd::Zero(3 * spec.grasps);
  dd[2] = 4e-3;
  for (int k = 0; k < 5; ++k) {
    if (control_step(model, *f.ws, *f.compliance) != StepStatus::kOk) std::abort();
    (void)f.compliance->apply_grasp_displacement(model, *f.ws, dd);
  }
  if (control_step(model, *f.ws, *f.compliance) != StepStatus::kOk) std::abort();
  return cache.emplace(key, std::move(f)).first->second;
}

void set_common_counters(benchmark::State& state, const Fixture& f) {
  state.counters["dofs"] = f.model->num_dofs();
  state.counters["tets"] = f.model->num_tets();
  state.counters["nnz_L"] = f.ws->solver().nnz_l();
  state.counters["supernodes"] = f.ws->solver().num_supernodes();
}

void bm_assembly(benchmark::State& state, const CaseSpec& spec) {
  Fixture& f = fixture(spec);
  for (auto _ : state) {
    benchmark::DoNotOptimize(assemble(*f.model, *f.ws, true));
    benchmark::ClobberMemory();
  }
  set_common_counters(state, f);
}

void bm_factorize(benchmark::State& state, const CaseSpec& spec) {
  Fixture& f = fixture(spec);
  (void)assemble(*f.model, *f.ws, true);
  for (auto _ : state) {
    benchmark::DoNotOptimize(factorize(*f.model, *f.ws));
  }
  set_common_counters(state, f);
  state.counters["flops"] =
      benchmark::Counter(f.ws->solver().factor_flops(), benchmark::Counter::kIsIterationInvariantRate);
}

// The 3·n_g solves alone (into the compliance's own buffers' shapes): ours,
// or the same 60 through cholmod_solve2 (allocates per call), for comparison.
void run_solves(benchmark::State& state, const CaseSpec& spec, bool with_cholmod) {
  Fixture& f = fixture(spec);
  (void)assemble(*f.model, *f.ws, true);
  (void)factorize(*f.model, *f.ws);
  const int n = f.model->num_dofs();
  const int nrhs = 3 * kCandidates;
  Eigen::MatrixXd B = Eigen::MatrixXd::Random(n, nrhs);
  Eigen::MatrixXd X(n, nrhs);
  CholmodSolver& solver = f.ws->solver();
  for (auto _ : state) {
    const bool ok = with_cholmod ? solver.solve_with_cholmod(B.data(), X.data(), nrhs)
                                 : solver.solve(B.data(), X.data(), nrhs);
    benchmark::DoNotOptimize(ok);
    benchmark::ClobberMemory();
  }
  set_common_counters(state, f);
  // Forward + backward: 2 flops per entry of L per right-hand side, each way;
  // ours works on 64 columns (padded to a multiple of 8).
  const double columns = with_cholmod ? nrhs : 64.0;
  state.counters["flops"] =
      benchmark::Counter(4.0 * solver.nnz_l() * columns, benchmark::Counter::kIsIterationInvariantRate);
}

void bm_solves(benchmark::State& state, const CaseSpec& spec) { run_solves(state, spec, false); }
void bm_solves_cholmod(benchmark::State& state, const CaseSpec& spec) { run_solves(state, spec, true); }

void bm_compliance(benchmark::State& state, const CaseSpec& spec) {
  Fixture& f = fixture(spec);
  (void)assemble(*f.model, *f.ws, true);
  (void)factorize(*f.model, *f.ws);
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.compliance->compute(*f.model, *f.ws));
    benchmark::ClobberMemory();
  }
  set_common_counters(state, f);
}

void bm_control_step(benchmark::State& state, const CaseSpec& spec) {
  Fixture& f = fixture(spec);
  for (auto _ : state) {
    benchmark::DoNotOptimize(control_step(*f.model, *f.ws, *f.compliance));
    benchmark::ClobberMemory();
  }
  set_common_counters(state, f);
  state.counters["flops"] = benchmark::Counter(
      f.ws->solver().factor_flops() + 4.0 * f.ws->solver().nnz_l() * padded_rhs_count(3 * spec.grasps),
      benchmark::Counter::kIsIterationInvariantRate);
  state.counters["n_g"] = spec.grasps;
}

// CHOLMOD's simplicial LLᵀ on the same matrix (cholmod_factorize; allocates),
// to compare with the supernodal path used by the kernel.
void bm_factorize_simplicial(benchmark::State& state, const CaseSpec& spec) {
  Fixture& f = fixture(spec);
  (void)assemble(*f.model, *f.ws, true);
  const Model& m = *f.model;
  cholmod_common c;
  cholmod_start(&c);
  c.nmethods = 1;
  c.method[0].ordering = CHOLMOD_NATURAL;
  c.postorder = 0;
  c.supernodal = CHOLMOD_SIMPLICIAL;
  c.final_ll = 1;
  cholmod_sparse A{};
  A.nrow = A.ncol = static_cast<std::size_t>(m.num_dofs());
  A.nzmax = static_cast<std::size_t>(m.nnz());
  A.p = const_cast<int*>(m.col_ptr().data());
  A.i = const_cast<int*>(m.row_idx().data());
  A.x = const_cast<double*>(f.ws->stiffness_values().data());
  A.stype = -1;
  A.itype = CHOLMOD_INT;
  A.xtype = CHOLMOD_REAL;
  A.dtype = CHOLMOD_DOUBLE;
  A.sorted = 1;
  A.packed = 1;
  cholmod_factor* L = cholmod_analyze(&A, &c);
  const double fl = c.fl;
  for (auto _ : state) {
    benchmark::DoNotOptimize(cholmod_factorize(&A, L, &c));
  }
  set_common_counters(state, f);
  state.counters["flops"] = benchmark::Counter(fl, benchmark::Counter::kIsIterationInvariantRate);
  cholmod_free_factor(&L, &c);
  cholmod_finish(&c);
}

const std::vector<CaseSpec>& cases() {
  static const std::vector<CaseSpec> list = {
      {"liver_1330", "liver.msh", "fixed"},
      {"tissue_2267", "tissue.msh", "fixed_edge"},
      {"liver_19595", "liver_fine.msh", "fixed"},
      {"box_1350", "", "", 9, 5, 5},
      {"box_5040", "", "", 14, 10, 6},
      {"box_20280", "", "", 20, 13, 13},
      {"box_48552", "", "", 28, 17, 17},
  };
  return list;
}

int register_all() {
  auto reg = [](const std::string& name, void (*fn)(benchmark::State&, const CaseSpec&),
                const CaseSpec& spec) {
    benchmark::RegisterBenchmark(name.c_str(), [fn, spec](benchmark::State& st) { fn(st, spec); })
        ->Unit(benchmark::kMicrosecond)
        ->ComputeStatistics(
            "max", [](const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); });
  };
  // The parts and the whole kernel (n_g = 20 candidates, n_f = 75 features).
  for (const CaseSpec& c : cases()) {
    reg("assembly/" + c.name, bm_assembly, c);
    reg("factorize/" + c.name, bm_factorize, c);
    reg("solves_3ng/" + c.name, bm_solves, c);
    reg("compliance_W_J/" + c.name, bm_compliance, c);
    reg("control_step/" + c.name, bm_control_step, c);
  }
  // Variants of the kernel: backward solve restricted to W's rows (planning),
  // and the control phase with 2 grasp points.
  for (const CaseSpec& c : cases()) {
    CaseSpec partial = c;
    partial.full_response = false;
    reg("control_step_partial/" + c.name, bm_control_step, partial);
    CaseSpec two = c;
    two.grasps = 2;
    reg("control_step_2_grasps/" + c.name, bm_control_step, two);
  }
  // Alternatives measured to choose: CHOLMOD's own numeric factorisation and
  // solve, simplicial LLᵀ, each ordering alone.
  for (const CaseSpec& c : cases()) {
    CaseSpec cm = c;
    cm.numeric = NumericFactorization::kCholmod;
    reg("factorize_cholmod_numeric/" + c.name, bm_factorize, cm);
    reg("solves_3ng_cholmod_solve2/" + c.name, bm_solves_cholmod, c);
    if (c.name != "box_48552") reg("factorize_simplicial/" + c.name, bm_factorize_simplicial, c);
    for (Ordering o : {Ordering::kAmd, Ordering::kMetis, Ordering::kNestedDissection}) {
      CaseSpec s = c;
      s.ordering = o;
      const char* tag = o == Ordering::kAmd ? "amd" : o == Ordering::kMetis ? "metis" : "nesdis";
      reg(std::string("factorize_") + tag + "/" + c.name, bm_factorize, s);
    }
  }
  std::printf("OpenBLAS: %s (parallel build: %d); CHOLMOD and OpenBLAS limited to the calling thread\n",
              openblas_config(), openblas_parallel_build());
  return 0;
}

const int registered = register_all();

}  // namespace
}  // namespace softgrasp::fem
