// IOS: point cloud → (transform, ICP) → deformable registration → δ_f^r at
// the scene's feature nodes.

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/planner/targets.hpp"

namespace softgrasp::planner {

namespace {

// Rejects a cloud that cannot be of this organ in this frame: silently
// registering it would produce a target, and a plan, for nothing real.
void check_plausible(const Eigen::Matrix3Xd& points, const Eigen::Matrix3Xd& current,
                     const CloudTargetOptions& o, std::string_view source, std::string_view stage) {
  const cloud::Aabb mesh_box = cloud::bounding_box(current);
  const double diagonal = mesh_box.diagonal();
  const double offset = (cloud::centroid(points) - mesh_box.center()).norm();
  if (offset > o.max_centroid_offset * diagonal) {
    throw core::InputError(
        fmt::format("{}: the cloud's centroid is {:.3g} m from the mesh's centre {}, more than {} × the "
                    "mesh's size ({:.3g} m): "
                    "wrong frame (cloud_to_mesh) or units (millimetres instead of metres)?",
                    source, offset, stage, o.max_centroid_offset, diagonal));
  }
  const double extent = cloud::bounding_box(points).diagonal();
  if (extent > o.max_extent_ratio * diagonal) {
    throw core::InputError(fmt::format(
        "{}: the cloud spans {:.3g} m {}, more than {} × the mesh's {:.3g} m: unsegmented background, or "
        "millimetres instead of metres?",
        source, extent, stage, o.max_extent_ratio, diagonal));
  }
}

// Seed of the thinning: one fixed subset per cloud.
constexpr std::uint64_t kThinningSeed = 0x5eed'c10d;
// A spread across the main axis below this fraction of the spread along it
// is a line: no surface to register onto.
constexpr double kMinRelativeSpread = 1e-3;

// Refuses a cloud of fewer than `min_points` distinct points, or of points on
// a line (or at one point): registering it would make up a surface (50 copies
// of one point, or 100 on a line, planned a 178 N grasp).
void check_spread(const Eigen::Matrix3Xd& points, int min_points, std::string_view source) {
  std::vector<std::array<double, 3>> sorted(static_cast<std::size_t>(points.cols()));
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    sorted[static_cast<std::size_t>(i)] = {points(0, i), points(1, i), points(2, i)};
  }
  std::sort(sorted.begin(), sorted.end());
  const auto distinct = static_cast<std::size_t>(std::unique(sorted.begin(), sorted.end()) - sorted.begin());
  if (distinct < static_cast<std::size_t>(min_points)) {
    throw core::InputError(
        fmt::format("{}: {} points, but only {} distinct: at least {} distinct points needed "
                    "for a registration",
                    source, points.cols(), distinct, min_points));
  }
  const Eigen::Vector3d mean = points.rowwise().mean();
  const Eigen::Matrix3Xd centred = points.colwise() - mean;
  const Eigen::Matrix3d covariance = centred * centred.transpose() / static_cast<double>(points.cols());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(covariance, Eigen::EigenvaluesOnly);
  // Standard deviations along the principal axes, ascending.
  const Eigen::Vector3d spread = eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  if (!(spread(1) >= kMinRelativeSpread * spread(2))) {
    throw core::InputError(
        fmt::format("{}: the {} points lie on a line (spread {:.3g} m along it, {:.3g} m across): a cloud of "
                    "a surface is "
                    "needed (a depth image of the organ)",
                    source, points.cols(), spread(2), spread(1)));
  }
}

}  // namespace

FeatureTarget cloud_target(const fem::Scene& scene, const fem::Model& model, const Eigen::Matrix3Xd& current,
                           const cloud::PointCloud& cloud, const CloudTargetOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const std::string& source = cloud.source;
  cloud::check_cloud(cloud);
  if (scene.feature_nodes.empty()) {
    throw core::InputError(
        fmt::format("{}: the scene has no feature points (IOS needs 'features', e.g. {{auto: 75}})",
                    scene.path.string()));
  }
  if (model.num_nodes() != scene.mesh.num_nodes()) {
    throw core::InputError(fmt::format("{}: the model has {} nodes, the scene's mesh {}", source,
                                       model.num_nodes(), scene.mesh.num_nodes()));
  }
  if (current.cols() != model.num_nodes() || !current.allFinite()) {
    throw core::InputError(fmt::format("{}: current positions must be 3 × {} and finite (got 3 × {})", source,
                                       model.num_nodes(), current.cols()));
  }
  if (cloud.size() < options.min_points) {
    throw core::InputError(fmt::format(
        "{}: {} point(s){}, at least {} needed for a registration", source, cloud.size(),
        cloud.dropped_points > 0 ? fmt::format(" after dropping {} non-finite ones", cloud.dropped_points)
                                 : std::string(),
        options.min_points));
  }
  if (options.max_points < options.min_points) {
    throw core::InputError(fmt::format("CloudTargetOptions.max_points: expected ≥ min_points = {}, got {}",
                                       options.min_points, options.max_points));
  }

  FeatureTarget out;
  out.kind = TargetKind::kPointCloud;
  out.source = source;
  out.diagnostics.dropped_points = cloud.dropped_points;

  // Thinned before anything else: every later stage is at least linear in the points.
  Eigen::Matrix3Xd points = cloud::transformed(
      cloud::thinned(cloud.points, options.max_points, kThinningSeed), options.cloud_to_mesh);
  if (points.cols() < cloud.size()) out.diagnostics.thinned_from = cloud.size();
  out.diagnostics.cloud_points = points.cols();
  check_spread(points, options.min_points, source);
  check_plausible(points, current, options, source, "(after the cloud_to_mesh transform)");
  if (options.align) {
    cloud::IcpResult icp = cloud::icp_to_surface(points, scene.surface, current, options.icp);
    if (icp.stop == cloud::IcpStop::kTooFewCorrespondences) {
      throw core::InputError(fmt::format("{}: rigid alignment failed: {}", source, icp.message));
    }
    points = cloud::transformed(points, icp.transform);
    check_plausible(points, current, options, source, "(after ICP)");
    out.diagnostics.icp = std::move(icp);
  }

  RegistrationResult reg = register_deformable(model, scene.surface, current, points, options.registration);
  const double limit = options.max_chamfer_after > 0.0 ? options.max_chamfer_after
                                                       : 0.05 * cloud::bounding_box(current).diagonal();
  // The cloud → surface half only: it says whether the model explains the
  // cloud, and unlike the surface → cloud half it stays small for a
  // partial view (unseen surface is far from the cloud by design).
  if (!(reg.chamfer_after.a_to_b <= limit)) {
    throw core::InputError(fmt::format(
        "{}: the FE model could not be fitted to the cloud: mean cloud-to-surface distance {:.2f} mm after "
        "registration (limit {:.2f} mm): {}",
        source, 1e3 * reg.chamfer_after.a_to_b, 1e3 * limit, reg.message));
  }
  out.diagnostics.chamfer_before = reg.chamfer_before;
  out.diagnostics.chamfer_after = reg.chamfer_after;
  out.diagnostics.chamfer_history = reg.chamfer_history;
  out.diagnostics.registration_iterations = reg.iterations;
  out.diagnostics.registration_stop = reg.stop;
  out.diagnostics.registration_message = reg.message;
  out.registered_positions = std::move(reg.positions);
  out.registered_cloud = std::move(points);

  out.features.reserve(scene.feature_nodes.size());
  for (const fem::Index n : scene.feature_nodes) {
    FeaturePoint f;
    f.node = n;
    f.point = fem::ConstraintPoint::at_node(n);
    f.current = current.col(n);
    f.target = out.registered_positions.col(n);
    out.features.push_back(std::move(f));
  }
  out.diagnostics.elapsed_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return out;
}

FeatureTarget cloud_target(const fem::Scene& scene, const cloud::PointCloud& cloud,
                           const CloudTargetOptions& options) {
  const fem::Model model(scene.mesh, scene.material, scene.fixed_nodes);
  return cloud_target(scene, model, scene.mesh.nodes, cloud, options);
}

FeatureTarget load_cloud_target(const fem::Scene& scene, const std::filesystem::path& path,
                                const CloudTargetOptions& options) {
  return cloud_target(scene, cloud::read_point_cloud(path, options.read), options);
}

}  // namespace softgrasp::planner
