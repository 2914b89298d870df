// Target pipeline timings on the shipped liver (setup-time code, not the RT
// loop): registration of a 10k-point cloud of a forward-FEM deformation, and
// its parts (k-d tree, surface queries, Chamfer, ICP, the whole IOS target).
//
//   planner_bench --benchmark_filter='Registration|Cloud|Icp|Chamfer'
//
// Counters: iterations of the registration, Chamfer before/after (mm), and the
// largest / RMS error of the recovered feature displacements (mm).

#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>

#include "softgrasp/cloud/chamfer.hpp"
#include "softgrasp/cloud/icp.hpp"
#include "softgrasp/cloud/kd_tree.hpp"
#include "softgrasp/cloud/point_cloud.hpp"
#include "softgrasp/cloud/surface_locator.hpp"
#include "softgrasp/fem/fem_model.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/fem/static_solver.hpp"
#include "softgrasp/planner/registration.hpp"
#include "softgrasp/planner/targets.hpp"

namespace softgrasp::planner {
namespace {

struct Fixture {
  fem::Scene scene;
  Eigen::Matrix3Xd deformed;
  Eigen::Matrix3Xd cloud;  // 10k points of the deformed surface, 0.5 mm noise

  Fixture() : scene(fem::load_scene(std::string(SOFTGRASP_SOURCE_DIR) + "/config/scenes/liver.yaml")) {
    fem::Loads loads;
    loads.forces.push_back({scene.candidate_nodes.at(0), Eigen::Vector3d(0.0, 0.0, 2.0)});
    fem::StaticSettings settings;
    settings.load_steps = 4;
    deformed = scene.mesh.nodes +
               fem::solve_static(scene.mesh, scene.material, scene.fixed_nodes, loads, settings).displacement;
    cloud = cloud::surface_point_positions(cloud::sample_surface_points(scene.surface, deformed, 10000, 1),
                                           deformed);
    cloud::SplitMix64 rng(2);
    for (Eigen::Index j = 0; j < cloud.cols(); ++j) {
      for (int a = 0; a < 3; ++a) cloud(a, j) += 0.5e-3 * rng.normal();
    }
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void BM_Registration10k(benchmark::State& state) {
  const Fixture& f = fixture();
  const fem::Model model(f.scene.mesh, f.scene.material, f.scene.fixed_nodes);
  RegistrationResult r;
  for (auto _ : state) {
    r = register_deformable(model, f.scene.surface, f.scene.mesh.nodes, f.cloud);
    benchmark::DoNotOptimize(r.positions.data());
  }
  double worst = 0.0;
  double sq = 0.0;
  double largest = 0.0;
  for (const fem::Index n : f.scene.feature_nodes) {
    const Eigen::Vector3d truth = f.deformed.col(n) - f.scene.mesh.nodes.col(n);
    const Eigen::Vector3d got = r.positions.col(n) - f.scene.mesh.nodes.col(n);
    largest = std::max(largest, truth.norm());
    worst = std::max(worst, (got - truth).norm());
    sq += (got - truth).squaredNorm();
  }
  state.counters["iterations"] = r.iterations;
  state.counters["chamfer_before_mm"] = 1e3 * r.chamfer_before.distance;
  state.counters["chamfer_after_mm"] = 1e3 * r.chamfer_after.distance;
  state.counters["feature_err_max_mm"] = 1e3 * worst;
  state.counters["feature_err_rms_mm"] =
      1e3 * std::sqrt(sq / static_cast<double>(f.scene.feature_nodes.size()));
  state.counters["feature_disp_max_mm"] = 1e3 * largest;
}
BENCHMARK(BM_Registration10k)->Unit(benchmark::kMillisecond);

void BM_CloudTarget10k(benchmark::State& state) {
  // The whole IOS path as the CLI runs it: checks, model, registration, features.
  const Fixture& f = fixture();
  const cloud::PointCloud cloud{f.cloud, "bench", 0};
  for (auto _ : state) {
    const FeatureTarget t = cloud_target(f.scene, cloud);
    benchmark::DoNotOptimize(t.features.data());
  }
}
BENCHMARK(BM_CloudTarget10k)->Unit(benchmark::kMillisecond);

void BM_KdTreeBuild10k(benchmark::State& state) {
  const Fixture& f = fixture();
  for (auto _ : state) {
    const cloud::KdTree tree(f.cloud);
    benchmark::DoNotOptimize(tree.size());
  }
}
BENCHMARK(BM_KdTreeBuild10k)->Unit(benchmark::kMicrosecond);

void BM_SurfaceClosest10k(benchmark::State& state) {
  const Fixture& f = fixture();
  const cloud::SurfaceLocator locator(f.scene.surface, f.deformed);
  for (auto _ : state) {
    double sum = 0.0;
    for (Eigen::Index j = 0; j < f.cloud.cols(); ++j) sum += locator.closest(f.cloud.col(j)).squared_distance;
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * f.cloud.cols());
}
BENCHMARK(BM_SurfaceClosest10k)->Unit(benchmark::kMicrosecond);

void BM_ChamferToSurface10k(benchmark::State& state) {
  const Fixture& f = fixture();
  for (auto _ : state) {
    const cloud::ChamferResult c = cloud::chamfer_to_surface(f.cloud, f.scene.surface, f.deformed);
    benchmark::DoNotOptimize(c.distance);
  }
}
BENCHMARK(BM_ChamferToSurface10k)->Unit(benchmark::kMicrosecond);

void BM_IcpToSurface10k(benchmark::State& state) {
  const Fixture& f = fixture();
  const Eigen::Matrix3Xd rest_cloud = cloud::surface_point_positions(
      cloud::sample_surface_points(f.scene.surface, f.scene.mesh.nodes, 10000, 3), f.scene.mesh.nodes);
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  motion.linear() =
      Eigen::AngleAxisd(10.0 * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  motion.translation() = Eigen::Vector3d(0.01, 0.0, 0.0);
  const Eigen::Matrix3Xd moved = cloud::transformed(rest_cloud, motion);
  cloud::IcpResult r;
  for (auto _ : state) {
    r = cloud::icp_to_surface(moved, f.scene.surface, f.scene.mesh.nodes);
    benchmark::DoNotOptimize(r.transform.data());
  }
  state.counters["iterations"] = r.iterations;
  state.counters["rms_um"] = 1e6 * r.rms_point_to_point;
}
BENCHMARK(BM_IcpToSurface10k)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace softgrasp::planner
