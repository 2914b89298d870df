#pragma once
// Private helpers shared by the point-cloud readers and writers
// (ply_io.cpp, pcd_io.cpp, xyz_io.cpp): a point sink that applies the
// NaN/Inf policy, and the formatting of written coordinates. Lines, tokens
// and numbers are read with core::LineScanner and core/text.hpp.

#include <fmt/format.h>

#include <cmath>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "softgrasp/cloud/point_cloud.hpp"
#include "softgrasp/cloud/point_cloud_io.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::cloud::detail {

/// "<source>: <where>: <what>" as a core::InputError.
[[noreturn]] void fail(std::string_view source, std::string_view where, std::string_view what);

/// Collects points and applies the NaN/Inf policy.
class PointSink {
 public:
  PointSink(std::string_view source, NonFinitePolicy policy, std::size_t expected)
      : source_(source), policy_(policy) {
    coords_.reserve(3 * expected);
  }

  /// `fail_here(message)` is called only on error and throws with the
  /// point's location (a text line, "vertex 7" of a binary body).
  template <typename Fail>
  void add(double x, double y, double z, Fail&& fail_here) {
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
      if (policy_ == NonFinitePolicy::kDrop) {
        ++dropped_;
        return;
      }
      fail_here(fmt::format(
          "non-finite coordinate ({}, {}, {}); use NonFinitePolicy::kDrop to skip such points", x, y, z));
    }
    coords_.push_back(x);
    coords_.push_back(y);
    coords_.push_back(z);
  }

  [[nodiscard]] PointCloud finish() const;

 private:
  std::string_view source_;
  NonFinitePolicy policy_;
  std::vector<double> coords_;
  std::size_t dropped_ = 0;
};

[[nodiscard]] PointCloud parse_ply(std::string_view bytes, std::string_view source,
                                   const CloudReadOptions& options);
[[nodiscard]] PointCloud parse_pcd(std::string_view bytes, std::string_view source,
                                   const CloudReadOptions& options);
[[nodiscard]] PointCloud parse_xyz(std::string_view bytes, std::string_view source,
                                   const CloudReadOptions& options);

[[nodiscard]] std::string encode_ply(const Eigen::Matrix3Xd& points, const CloudWriteOptions& options);
[[nodiscard]] std::string encode_pcd(const Eigen::Matrix3Xd& points, const CloudWriteOptions& options);
[[nodiscard]] std::string encode_xyz(const Eigen::Matrix3Xd& points, const CloudWriteOptions& options);

/// `text` with line breaks replaced by spaces (header comments are one line).
[[nodiscard]] std::string single_line(std::string_view text);
/// Shortest round-trip text of a coordinate at the written precision.
[[nodiscard]] std::string format_coordinate(double value, bool double_precision);
/// Appends the points: "x y z" lines, or each coordinate's little-endian
/// bytes, at the written precision (float or double).
void append_points(std::string& out, const Eigen::Matrix3Xd& points, bool binary, bool double_precision);

}  // namespace softgrasp::cloud::detail
