#pragma once
// Private helpers shared by the point-cloud readers and writers
// (ply_io.cpp, pcd_io.cpp, xyz_io.cpp): a line cursor that keeps line
// numbers for messages, tokenising, strict number parsing, and a point sink
// that applies the NaN/Inf policy.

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

/// Walks text line by line ("\n" or "\r\n"); line numbers are 1-based.
class LineCursor {
 public:
  explicit LineCursor(std::string_view text) : text_(text) {}

  /// The next line without its terminator; false at the end of the text.
  bool next(std::string_view& line) {
    if (offset_ >= text_.size()) return false;
    const std::size_t end = text_.find('\n', offset_);
    const std::size_t stop = end == std::string_view::npos ? text_.size() : end;
    line = text_.substr(offset_, stop - offset_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    offset_ = end == std::string_view::npos ? text_.size() : end + 1;
    ++line_;
    return true;
  }
  /// Number of the line last returned by next().
  [[nodiscard]] int line_number() const { return line_; }
  /// Byte offset just past the line last returned (where binary data starts).
  [[nodiscard]] std::size_t offset() const { return offset_; }

 private:
  std::string_view text_;
  std::size_t offset_ = 0;
  int line_ = 0;
};

[[nodiscard]] std::string_view trim(std::string_view s);
[[nodiscard]] std::string to_lower(std::string_view s);

/// Splits on spaces/tabs (and commas if `commas`); empty fields between two
/// commas are kept as empty tokens so "1,,2" is reported, not misread.
[[nodiscard]] std::vector<std::string_view> split_fields(std::string_view line, bool commas = false);

/// The whole token as a double (from_chars: decimal or exponent notation,
/// "nan", "inf"; a leading '+' is accepted). False if anything is left over.
[[nodiscard]] bool parse_double(std::string_view token, double& out);
/// The whole token as a non-negative integer.
[[nodiscard]] bool parse_count(std::string_view token, std::size_t& out);

/// "<source>: <where>: <what>" as a core::InputError.
[[noreturn]] void fail(std::string_view source, std::string_view where, std::string_view what);

/// Collects points and applies the NaN/Inf policy.
class PointSink {
 public:
  PointSink(std::string_view source, NonFinitePolicy policy, std::size_t expected)
      : source_(source), policy_(policy) {
    coords_.reserve(3 * expected);
  }

  /// `where` is called only on error, for the location ("line 12", "point 7").
  template <typename Where>
  void add(double x, double y, double z, Where&& where) {
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
      if (policy_ == NonFinitePolicy::kDrop) {
        ++dropped_;
        return;
      }
      fail(source_, where(),
           fmt::format("non-finite coordinate ({}, {}, {}); use NonFinitePolicy::kDrop to skip such points",
                       x, y, z));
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
/// Appends the little-endian bytes of a coordinate at the written precision.
void append_binary_coordinate(std::string& out, double value, bool double_precision);

}  // namespace softgrasp::cloud::detail
