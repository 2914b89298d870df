#include <gtest/gtest.h>

#include <chrono>
#include <algorithm>
#include <cstdio>

#include "libfem/fem_model.hpp"
#include "planner/registration.hpp"
#include "planner/surface_locator.hpp"
#include "target_test_support.hpp"

namespace softgrasp::planner {
namespace {

TEST(RegistrationLiver, Explore) {
  const fem::Scene& scene = test::liver_scene();
  const Eigen::Matrix3Xd& truth = test::liver_lifted();
  const Eigen::Matrix3Xd cloud = test::surface_cloud(truth, 3000, 7);
  const fem::Model model(scene.mesh, scene.material, scene.fixed_nodes);
  for (double beta : {3.0, 10.0, 30.0, 100.0}) {
    RegistrationOptions o;
    o.spring_stiffness = beta;
    const auto t0 = std::chrono::steady_clock::now();
    const RegistrationResult r = register_deformable(model, scene.surface, scene.mesh.nodes, cloud, o);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    double max_true = 0, max_err = 0, rms = 0;
    for (const fem::Index n : scene.feature_nodes) {
      const Eigen::Vector3d dt = truth.col(n) - scene.mesh.nodes.col(n);
      const Eigen::Vector3d dr = r.positions.col(n) - scene.mesh.nodes.col(n);
      max_true = std::max(max_true, dt.norm());
      max_err = std::max(max_err, (dt - dr).norm());
      rms += (dt - dr).squaredNorm();
    }
    {
      Eigen::VectorXd e = (truth - r.positions).colwise().norm().transpose();
      std::vector<int> idx(e.size()); for (int i=0;i<(int)idx.size();++i) idx[i]=i;
      std::sort(idx.begin(), idx.end(), [&](int a,int b){return e[a]>e[b];});
      for (int q=0;q<4;++q){ int n=idx[q]; Eigen::Vector3d dt=truth.col(n)-scene.mesh.nodes.col(n), dr=r.positions.col(n)-scene.mesh.nodes.col(n);
        std::printf("   node %d at (%.3f %.3f %.3f) true (%.1f %.1f %.1f) reg (%.1f %.1f %.1f) mm\n", n, scene.mesh.nodes(0,n),scene.mesh.nodes(1,n),scene.mesh.nodes(2,n), 1e3*dt.x(),1e3*dt.y(),1e3*dt.z(),1e3*dr.x(),1e3*dr.y(),1e3*dr.z()); }
      std::printf("   fit:"); for (double c : r.fit_history) std::printf(" %.2f", 1e3*c); std::printf("\n");
    }
    double max_all = (truth - scene.mesh.nodes).colwise().norm().maxCoeff();
    double err_all = (truth - r.positions).colwise().norm().maxCoeff();
    std::printf("beta %g: %s; feat max true %.2f mm max err %.2f mm rms %.2f mm; all-node max %.2f err %.2f; %.0f ms\n",
                beta, r.message.c_str(), 1e3 * max_true, 1e3 * max_err, 1e3 * std::sqrt(rms / scene.feature_nodes.size()),
                1e3 * max_all, 1e3 * err_all, ms);
  }
}

}  // namespace
}  // namespace softgrasp::planner
namespace softgrasp::planner {
namespace {
TEST(RegistrationLiver, ExploreResidual) {
  const fem::Scene& scene = test::liver_scene();
  const Eigen::Matrix3Xd& truth = test::liver_lifted();
  const Eigen::Matrix3Xd cloud = test::surface_cloud(truth, 3000, 7);
  const fem::Model model(scene.mesh, scene.material, scene.fixed_nodes);
  RegistrationOptions o;
  o.spring_stiffness = 100;
  const RegistrationResult r = register_deformable(model, scene.surface, scene.mesh.nodes, cloud, o);
  SurfaceLocator loc(scene.surface, r.positions);
  std::vector<std::pair<double,int>> d;
  for (int j = 0; j < cloud.cols(); ++j) d.push_back({std::sqrt(loc.closest(cloud.col(j)).squared_distance), j});
  std::sort(d.rbegin(), d.rend());
  for (int q = 0; q < 10; ++q) { int j = d[q].second; auto h = loc.closest(cloud.col(j));
    std::printf("cloud %d at (%.3f %.3f %.3f) dist %.2f mm, tri nodes %d %d %d bary %.2f %.2f %.2f\n", j, cloud(0,j), cloud(1,j), cloud(2,j), 1e3*d[q].first, h.point.nodes[0], h.point.nodes[1], h.point.nodes[2], h.point.barycentric[0], h.point.barycentric[1], h.point.barycentric[2]); }
  double mean = 0; for (auto& p : d) mean += p.first; std::printf("mean %.3f mm\n", 1e3*mean/d.size());
  // distance of the truth nodes to registered surface
  for (int n : {283, 261, 282, 302}) std::printf("node %d truth (%.4f %.4f %.4f) reg (%.4f %.4f %.4f) dist-to-reg-surface %.2f mm\n", n, truth(0,n), truth(1,n), truth(2,n), r.positions(0,n), r.positions(1,n), r.positions(2,n), 1e3*std::sqrt(loc.closest(truth.col(n)).squared_distance));
}
}  // namespace
}  // namespace softgrasp::planner
