// Format dispatch, file access and the helpers shared by the readers.

#include "softgrasp/cloud/point_cloud_io.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cstring>
#include <fstream>
#include <iterator>

#include "cloud_parsing.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::cloud {

namespace detail {

static_assert(std::endian::native == std::endian::little,
              "the binary PLY/PCD code copies little-endian data as is");

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

std::string to_lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

std::vector<std::string_view> split_fields(std::string_view line, bool commas) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  bool after_comma = false;
  while (i < line.size()) {
    const char c = line[i];
    if (c == ' ' || c == '\t') {
      ++i;
      continue;
    }
    if (commas && c == ',') {
      if (after_comma || out.empty()) out.emplace_back();  // ",," or a leading ','
      after_comma = true;
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && !(commas && line[j] == ',')) ++j;
    out.push_back(line.substr(i, j - i));
    after_comma = false;
    i = j;
  }
  if (after_comma) out.emplace_back();  // a trailing ','
  return out;
}

bool parse_double(std::string_view token, double& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const char* first = token.data();
  const char* last = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(first, last, out);
  return ec == std::errc() && ptr == last;
}

bool parse_count(std::string_view token, std::size_t& out) {
  if (token.empty()) return false;
  const char* last = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), last, out);
  return ec == std::errc() && ptr == last;
}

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

}  // namespace detail

std::optional<CloudFormat> cloud_format_from_path(const std::filesystem::path& path) {
  const std::string ext = detail::to_lower(path.extension().string());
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
  std::ifstream in(path, std::ios::binary);
  if (!in) throw core::InputError(fmt::format("{}: cannot open the point-cloud file", name));
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw core::InputError(fmt::format("{}: read error", name));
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
