#pragma once
// A point cloud as the target pipeline sees it (positions only; colours,
// intensities and normals of the file are not needed after segmentation),
// and the small geometric helpers the checks and tests share: bounding box,
// centroid, rigid transform, and deterministic uniform sampling of a mesh
// surface (what a depth camera would see of a fully visible organ).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/surface.hpp"

namespace softgrasp::cloud {

struct PointCloud {
  /// Positions, one column per point (m).
  Eigen::Matrix3Xd points;
  /// File the cloud was read from (or a description); named in messages.
  std::string source;
  /// Points the reader dropped because a coordinate was NaN/Inf (only with
  /// NonFinitePolicy::kDrop, point_cloud_io.hpp).
  std::size_t dropped_points = 0;

  [[nodiscard]] Eigen::Index size() const { return points.cols(); }
  [[nodiscard]] bool empty() const { return points.cols() == 0; }
};

/// Axis-aligned bounding box (m).
struct Aabb {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();

  [[nodiscard]] double diagonal() const { return (max - min).norm(); }
  [[nodiscard]] Eigen::Vector3d center() const { return 0.5 * (min + max); }
};

/// Bounding box of the columns of `points` (requires at least one column).
[[nodiscard]] Aabb bounding_box(const Eigen::Matrix3Xd& points);

/// Mean of the columns (requires at least one column).
[[nodiscard]] Eigen::Vector3d centroid(const Eigen::Matrix3Xd& points);

/// Throws core::InputError naming `cloud.source` and the first point with a
/// NaN/Inf coordinate (0-based index), or if the cloud is empty.
void check_cloud(const PointCloud& cloud);

/// At most `max_points` of the columns of `points`: all of them if there are
/// no more, else a uniformly random subset of exactly `max_points`, in their
/// original order, the same for the same seed on every platform (selection
/// sampling, one pass: O(n)).
[[nodiscard]] Eigen::Matrix3Xd thinned(const Eigen::Matrix3Xd& points, Eigen::Index max_points,
                                       std::uint64_t seed);

/// `transform` applied to every point (a copy).
[[nodiscard]] Eigen::Matrix3Xd transformed(const Eigen::Matrix3Xd& points,
                                           const Eigen::Isometry3d& transform);

/// `count` points uniformly distributed over the surface (probability
/// proportional to area at positions `x`), as barycentric surface points so
/// that the same material points can be evaluated at other positions.
/// Deterministic for a seed on every platform (own splitmix64 generator,
/// not std:: distributions, whose output is implementation-defined).
[[nodiscard]] std::vector<fem::SurfacePoint> sample_surface_points(const fem::SurfaceMesh& surface,
                                                                   const Eigen::Matrix3Xd& x, int count,
                                                                   std::uint64_t seed);

/// Positions of surface points at nodal positions `x` (m), one column each.
[[nodiscard]] Eigen::Matrix3Xd surface_point_positions(const std::vector<fem::SurfacePoint>& points,
                                                       const Eigen::Matrix3Xd& x);

/// Small deterministic generator for tests, samplers and benchmarks
/// (splitmix64): the same numbers everywhere.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Standard normal (Box–Muller).
  double normal();

 private:
  std::uint64_t state_;
};

}  // namespace softgrasp::cloud
