#pragma once
// Point-cloud files: readers for PLY, PCD and XYZ, and writers for the same
// (tests, shipped examples, the simulator). Only the x, y, z coordinates are
// read; every other property or field is skipped. Errors are core::InputError
// naming the file, the line (text formats) or point (binary data) and the
// problem.
//
// PLY: `format ascii 1.0` or `format binary_little_endian 1.0`; an element
//   `vertex` with scalar properties x, y, z of type float/float32 or
//   double/float64; other properties (scalar or list) and other elements
//   (faces, edges, in any order) are skipped. binary_big_endian is an error.
// PCD: v0.7 (`VERSION 0.7` or `.7`), FIELDS containing x y z (COUNT 1, TYPE
//   F, SIZE 4 or 8), any other fields skipped (any TYPE/SIZE/COUNT), DATA
//   ascii or binary. DATA binary_compressed (LZF) is an error with the
//   conversion command to use.
// XYZ (.xyz, .txt): one point per line, at least 3 numbers x y z separated
//   by whitespace and/or commas (further columns ignored: normals, colours);
//   `#` starts a comment; blank lines are skipped.
//
// NaN/Inf coordinates: an error by default; NonFinitePolicy::kDrop drops
// such points (organized PCD clouds from PCL mark missing depth with NaN) and
// counts them in PointCloud::dropped_points.

#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "softgrasp/cloud/point_cloud.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::cloud {

enum class CloudFormat { kPly, kPcd, kXyz };

/// The largest cloud file read_point_cloud accepts: 512 MiB, a 10^7-point
/// ascii cloud (~300 MB), which the target pipeline thins to what a
/// registration uses (planner::kMaxRegistrationPoints); a depth camera's
/// frame with colour and normals is ~50 MB. A larger file, or a device that
/// never ends, is refused before it is read.
inline constexpr std::size_t kMaxCloudFileBytes = std::size_t{512} << 20;

enum class NonFinitePolicy {
  /// A NaN/Inf coordinate is a core::InputError naming the line or point.
  kError,
  /// Points with a NaN/Inf coordinate are dropped and counted.
  kDrop,
};

struct CloudReadOptions {
  NonFinitePolicy non_finite = NonFinitePolicy::kError;
};

/// The format for a file name's extension (case-insensitive): .ply, .pcd,
/// .xyz or .txt; nullopt otherwise.
[[nodiscard]] std::optional<CloudFormat> cloud_format_from_path(const std::filesystem::path& path);

/// Reads a cloud, choosing the format by extension (cloud_format_from_path;
/// an unknown extension is a core::InputError). An empty file or one without
/// points is returned as an empty cloud; the target pipeline rejects it
/// (check_cloud) with the file's name.
[[nodiscard]] PointCloud read_point_cloud(const std::filesystem::path& path,
                                          const CloudReadOptions& options = {});

/// Parses file contents (`bytes`, binary-safe) in `format`; `source` names
/// the data in messages.
[[nodiscard]] PointCloud parse_point_cloud(std::string_view bytes, CloudFormat format,
                                           std::string_view source, const CloudReadOptions& options = {});

struct CloudWriteOptions {
  CloudFormat format = CloudFormat::kPly;
  /// PLY binary_little_endian / PCD DATA binary; ignored for XYZ (text only).
  bool binary = true;
  /// double (float64) coordinates instead of float (float32).
  bool double_precision = false;
  /// A comment line for the header (PLY `comment`, PCD/XYZ `#`); may be empty.
  std::string comment;
};

/// The file contents for `points` (m).
[[nodiscard]] std::string encode_point_cloud(const Eigen::Matrix3Xd& points,
                                             const CloudWriteOptions& options);

/// Writes encode_point_cloud() to `path`; throws core::InputError if the file
/// cannot be written.
void write_point_cloud(const std::filesystem::path& path, const Eigen::Matrix3Xd& points,
                       const CloudWriteOptions& options);

}  // namespace softgrasp::cloud
