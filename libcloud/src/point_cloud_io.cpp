// Format dispatch, file access and the helpers shared by the readers.

#include "softgrasp/cloud/point_cloud_io.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <fstream>

#include "cloud_parsing.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/core/text.hpp"

namespace softgrasp::cloud {

namespace detail {

static_assert(std::endian::native == std::endian::little,
              "the binary PLY/PCD code copies little-endian data as is");

void fail(std::string_view source, std::string_view where, std::string_view what) {
  if (where.empty()) throw core::InputError(fmt::format("{}: {}", source, what));
  throw core::InputError(fmt::format("{}: {}: {}", source, where, what));
}

PointCloud PointSink::finish() const {
  PointCloud cloud;
  cloud.source = std::string(source_);
  cloud.dropped_points = dropped_;
  const auto n = static_cast<Eigen::Index>(coords_.size() / 3);
  cloud.points = Eigen::Map<const Eigen::Matrix3Xd>(coords_.data(), 3, n);
  return cloud;
}

std::string single_line(std::string_view text) {
  std::string out(text);
  std::replace_if(
      out.begin(), out.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  return out;
}

std::string format_coordinate(double value, bool double_precision) {
  // fmt's "{}" is the shortest text that reads back to the same value.
  return double_precision ? fmt::format("{}", value) : fmt::format("{}", static_cast<float>(value));
}

namespace {

/// The little-endian bytes of a coordinate at the written precision.
void append_binary_coordinate(std::string& out, double value, bool double_precision) {
  char bytes[8];
  if (double_precision) {
    std::memcpy(bytes, &value, 8);
    out.append(bytes, 8);
  } else {
    const auto f = static_cast<float>(value);
    std::memcpy(bytes, &f, 4);
    out.append(bytes, 4);
  }
}

}  // namespace

void append_points(std::string& out, const Eigen::Matrix3Xd& points, bool binary, bool double_precision) {
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    if (binary) {
      for (int a = 0; a < 3; ++a) append_binary_coordinate(out, points(a, i), double_precision);
    } else {
      out += fmt::format("{} {} {}\n", format_coordinate(points(0, i), double_precision),
                         format_coordinate(points(1, i), double_precision),
                         format_coordinate(points(2, i), double_precision));
    }
  }
}

}  // namespace detail

std::optional<CloudFormat> cloud_format_from_path(const std::filesystem::path& path) {
  const std::string ext = core::to_lower(path.extension().string());
  if (ext == ".ply") return CloudFormat::kPly;
  if (ext == ".pcd") return CloudFormat::kPcd;
  if (ext == ".xyz" || ext == ".txt") return CloudFormat::kXyz;
  return std::nullopt;
}

PointCloud parse_point_cloud(std::string_view bytes, CloudFormat format, std::string_view source,
                             const CloudReadOptions& options) {
  switch (format) {
    case CloudFormat::kPly:
      return detail::parse_ply(bytes, source, options);
    case CloudFormat::kPcd:
      return detail::parse_pcd(bytes, source, options);
    case CloudFormat::kXyz:
      return detail::parse_xyz(bytes, source, options);
  }
  throw core::InputError(fmt::format("{}: unknown point-cloud format", source));
}

PointCloud read_point_cloud(const std::filesystem::path& path, const CloudReadOptions& options) {
  const std::string name = path.string();
  const auto format = cloud_format_from_path(path);
  if (!format) {
    throw core::InputError(
        fmt::format("{}: unknown point-cloud extension '{}' (expected .ply, .pcd, .xyz or .txt)", name,
                    path.extension().string()));
  }
  const std::string bytes = core::read_file(path, "point-cloud file", kMaxCloudFileBytes);
  return parse_point_cloud(bytes, *format, name, options);
}

std::string encode_point_cloud(const Eigen::Matrix3Xd& points, const CloudWriteOptions& options) {
  switch (options.format) {
    case CloudFormat::kPly:
      return detail::encode_ply(points, options);
    case CloudFormat::kPcd:
      return detail::encode_pcd(points, options);
    case CloudFormat::kXyz:
      return detail::encode_xyz(points, options);
  }
  return {};
}

void write_point_cloud(const std::filesystem::path& path, const Eigen::Matrix3Xd& points,
                       const CloudWriteOptions& options) {
  const std::string bytes = encode_point_cloud(points, options);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw core::InputError(fmt::format("{}: cannot open for writing", path.string()));
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw core::InputError(fmt::format("{}: write error", path.string()));
}

}  // namespace softgrasp::cloud
