#pragma once
// Targets: from what the user or the camera gives to the desired feature
// motion δ_f^r at feature points of the FE model (paper §4.2). Two inputs:
//
//  IOK (key points, §4.2.1). A key-point CSV (key_points.hpp): where each
//    key point is now and where it must go. The current position picks the
//    feature point on the FE surface at the current nodal positions: the
//    closest surface vertex (the paper), or the closest point of the surface
//    as a barycentric point on a triangle (exact: no vertex-snapping offset).
//    Its target is, by default, its current position plus the key point's
//    motion (TargetTransfer::kDisplacement), so the snapping offset (up to
//    half an edge, ~1 cm on the shipped liver) is not demanded as motion;
//    kAbsolute uses the key point's target position as is (the literal
//    reading of the paper).
//  IOS (point cloud, §4.2.2). A PLY/PCD/XYZ cloud of the target shape →
//    optional fixed transform (camera → mesh) → optional rigid ICP onto the
//    current surface → deformable registration of the FE model onto the
//    cloud (registration.hpp) → δ_f^r at the scene's feature nodes
//    (Scene::feature_nodes, 75 evenly spread surface nodes on the liver).
//
// Either way the result is a FeatureTarget: the feature points (as the H
// rows libfem's Compliance takes), their current and target positions, and
// diagnostics. Bad input is a core::InputError (target_error.hpp) naming the
// file, the line or field and the problem; see docs/targets.md for the full
// list. In particular: at least one key point (min_key_points); the selection
// QP for k grasp points needs at least k feature points for a unique
// least-squares force, and the paper's all-candidate QP needs n_f ≥ n_g
// (Proposition 1) — check with require_feature_count().

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "softgrasp/cloud/chamfer.hpp"
#include "softgrasp/cloud/icp.hpp"
#include "softgrasp/cloud/key_points.hpp"
#include "softgrasp/cloud/point_cloud.hpp"
#include "softgrasp/cloud/point_cloud_io.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/compliance.hpp"
#include "softgrasp/fem/fem_model.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/fem/surface.hpp"
#include "softgrasp/planner/registration.hpp"

namespace softgrasp::planner {

/// How a key point becomes a feature point.
enum class FeatureMapping {
  /// The closest surface vertex (paper §4.2.1).
  kClosestVertex,
  /// The closest point of the surface, barycentric on a triangle.
  kClosestSurfacePoint,
};

/// How a key point's target becomes the feature point's target.
enum class TargetTransfer {
  /// feature target = feature current + (key target − key current).
  kDisplacement,
  /// feature target = key target.
  kAbsolute,
};

/// Several key points mapped to the same feature point (the same vertex, or
/// surface points closer than 1e-9 m).
enum class DuplicatePolicy {
  /// A core::InputError naming the lines and the node tag: one feature cannot
  /// have two targets, and silently dropping one would plan for another task.
  kError,
  /// One feature point whose target is the mean of theirs.
  kMerge,
};

struct KeyPointOptions {
  FeatureMapping mapping = FeatureMapping::kClosestVertex;
  TargetTransfer transfer = TargetTransfer::kDisplacement;
  DuplicatePolicy duplicates = DuplicatePolicy::kError;
  /// Fewer key points than this is an error (≥ 1).
  int min_key_points = 1;
  /// A key point's current position farther than this from the surface is
  /// an error (m); 0: 5 % of the mesh's bounding-box diagonal (1.3 cm on the
  /// liver).
  double max_surface_distance = 0.0;
  /// A key point moving farther than this is an error (m); 0: the mesh's
  /// bounding-box diagonal (a unit or frame mistake, not a manipulation).
  double max_displacement = 0.0;
};

/// The most cloud points a registration uses (CloudTargetOptions::max_points):
/// a larger cloud is thinned to this many. Each registration iteration queries
/// every cloud point against the surface and the surface against the cloud
/// (docs/targets.md has the timings: ~2 s at this size on the liver); a depth
/// camera's 0.3–1 M points add time, not accuracy (a 4000-point cloud already
/// recovers the shipped targets to 5 %).
inline constexpr Eigen::Index kMaxRegistrationPoints = 50'000;

struct CloudTargetOptions {
  cloud::CloudReadOptions read;
  /// A cloud with more points (after NaN dropping) is thinned to this many,
  /// a uniformly random subset (cloud::thinned, fixed seed: the same cloud
  /// always gives the same target), before anything else runs on it; the
  /// diagnostics say so (thinned_from). ≥ min_points.
  Eigen::Index max_points = kMaxRegistrationPoints;
  /// Applied to the cloud first (camera → mesh frame extrinsics).
  Eigen::Isometry3d cloud_to_mesh = Eigen::Isometry3d::Identity();
  /// Rigid ICP of the (deformed) cloud onto the current surface before
  /// registration. Off by default: the deformation biases the pose (on the
  /// shipped liver target ≈ 1.3 mm / 0.9° even with 30 % trimming, ≈ 15 %
  /// feature error instead of ≈ 5 %), and registration cannot undo a pose
  /// error near the fixed region. Prefer calibrating cloud_to_mesh once by
  /// cloud::icp_to_surface() on a cloud of the organ at rest (docs/targets.md).
  bool align = false;
  cloud::IcpOptions icp = [] {
    cloud::IcpOptions o;
    o.trim_fraction = 0.3;
    return o;
  }();
  RegistrationOptions registration;
  /// Fewer points than this (after NaN dropping), or fewer distinct ones, is
  /// an error; so is a cloud whose points lie on a line (or at one point):
  /// its spread across its main axis is below 1e-3 of its spread along it.
  int min_points = 10;
  /// The cloud's centroid farther than this × the mesh's bounding-box
  /// diagonal from the box's centre (after the transform and the optional
  /// ICP) is an error: wrong frame or units.
  double max_centroid_offset = 2.0;
  /// The cloud's bounding-box diagonal larger than this × the mesh's is an
  /// error: unsegmented background or millimetres read as metres.
  double max_extent_ratio = 4.0;
  /// A registration ending with a mean cloud → surface distance
  /// (cloud::ChamferResult::a_to_b) above this (m) is an error: the model could not
  /// be fitted to the cloud. 0: 5 % of the bounding-box diagonal.
  double max_chamfer_after = 0.0;
};

/// One feature point: an H row-triple for the compliance and its positions.
struct FeaturePoint {
  /// The point as libfem's Compliance takes it (a node or a barycentric point).
  fem::ConstraintPoint point;
  /// Internal index of the node if the feature is a node, else −1.
  fem::Index node = -1;
  /// The surface point if the feature is barycentric (triangle ≥ 0).
  fem::SurfacePoint surface;
  /// δ_f: position now (m, mesh frame).
  Eigen::Vector3d current = Eigen::Vector3d::Zero();
  /// Desired position (m, mesh frame).
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  /// CSV lines of the key points that gave it (IOK), empty for IOS.
  std::vector<int> lines;

  /// δ_f^r as a displacement from now: target − current (m).
  [[nodiscard]] Eigen::Vector3d displacement() const { return target - current; }
};

enum class TargetKind { kKeyPoints, kPointCloud };

struct TargetDiagnostics {
  // IOK
  /// Key points read, and how many were merged into another's feature.
  int key_points = 0;
  int merged = 0;
  /// Largest distance of a key point's current position to the surface (m),
  /// and to its feature point (the vertex offset, closest-vertex mapping).
  double max_surface_distance = 0.0;
  double max_feature_offset = 0.0;
  // IOS
  /// Points registered (after NaN dropping and thinning).
  Eigen::Index cloud_points = 0;
  std::size_t dropped_points = 0;
  /// The cloud's size before it was thinned to max_points (0: not thinned).
  Eigen::Index thinned_from = 0;
  /// The ICP result if `align` was on.
  std::optional<cloud::IcpResult> icp;
  cloud::ChamferResult chamfer_before;
  cloud::ChamferResult chamfer_after;
  std::vector<double> chamfer_history;
  int registration_iterations = 0;
  RegistrationStop registration_stop = RegistrationStop::kConverged;
  std::string registration_message;
  /// Wall time of the whole target construction (ms).
  double elapsed_ms = 0.0;
};

struct FeatureTarget {
  TargetKind kind = TargetKind::kKeyPoints;
  /// The file (or description) the target came from.
  std::string source;
  std::vector<FeaturePoint> features;
  /// IOS: the registered nodal positions, 3 × num_nodes (m); empty for IOK.
  Eigen::Matrix3Xd registered_positions;
  /// IOS: the cloud they were registered onto (m, mesh frame: after
  /// thinning, cloud_to_mesh and the optional ICP), 3 × cloud_points; empty
  /// for IOK.
  Eigen::Matrix3Xd registered_cloud;
  TargetDiagnostics diagnostics;

  [[nodiscard]] int size() const { return static_cast<int>(features.size()); }
  /// The feature points for fem::Compliance, in order.
  [[nodiscard]] std::vector<fem::ConstraintPoint> constraint_points() const;
  /// Stacked 3·n_f vectors (m): δ_f, the targets, and δ_f^r − δ_f.
  [[nodiscard]] Eigen::VectorXd current_stacked() const;
  [[nodiscard]] Eigen::VectorXd target_stacked() const;
  [[nodiscard]] Eigen::VectorXd displacement_stacked() const;
  /// Mesh node tag per feature (user-facing id): the node, or for a
  /// barycentric feature the node with the largest weight (for display).
  [[nodiscard]] std::vector<fem::Tag> feature_tags(const fem::TetMesh& mesh) const;
  /// Largest ‖displacement‖ over the features (m).
  [[nodiscard]] double max_displacement() const;
};

/// Throws core::InputError ("<source>: N feature point(s), but <purpose> needs at
/// least M") if target.size() < needed.
void require_feature_count(const FeatureTarget& target, int needed, std::string_view purpose);

/// IOK at nodal positions `current` (3 × num_nodes, m).
[[nodiscard]] FeatureTarget key_point_target(const fem::Scene& scene, const Eigen::Matrix3Xd& current,
                                             std::span<const cloud::KeyPoint> key_points,
                                             std::string_view source, const KeyPointOptions& options = {});
/// IOK at the rest positions.
[[nodiscard]] FeatureTarget key_point_target(const fem::Scene& scene,
                                             std::span<const cloud::KeyPoint> key_points,
                                             std::string_view source, const KeyPointOptions& options = {});
/// Reads the CSV, then IOK at the rest positions.
[[nodiscard]] FeatureTarget load_key_point_target(const fem::Scene& scene, const std::filesystem::path& path,
                                                  const KeyPointOptions& options = {});

/// IOS with the caller's model (constrained nodes = the scene's fixed
/// nodes) at nodal positions `current`.
[[nodiscard]] FeatureTarget cloud_target(const fem::Scene& scene, const fem::Model& model,
                                         const Eigen::Matrix3Xd& current, const cloud::PointCloud& cloud,
                                         const CloudTargetOptions& options = {});
/// IOS at rest, building the model from the scene.
[[nodiscard]] FeatureTarget cloud_target(const fem::Scene& scene, const cloud::PointCloud& cloud,
                                         const CloudTargetOptions& options = {});
/// Reads the cloud (any supported format), then IOS at rest.
[[nodiscard]] FeatureTarget load_cloud_target(const fem::Scene& scene, const std::filesystem::path& path,
                                              const CloudTargetOptions& options = {});

/// By extension: .csv → key points, .ply/.pcd/.xyz/.txt → cloud; at rest.
[[nodiscard]] FeatureTarget load_target(const fem::Scene& scene, const std::filesystem::path& path,
                                        const KeyPointOptions& key_options = {},
                                        const CloudTargetOptions& cloud_options = {});

}  // namespace softgrasp::planner
