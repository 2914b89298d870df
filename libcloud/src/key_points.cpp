#include "softgrasp/cloud/key_points.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <fstream>
#include <iterator>

#include "cloud_parsing.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::cloud {

namespace {

constexpr std::array<std::string_view, 6> kColumns{"x", "y", "z", "tx", "ty", "tz"};

// Splits on commas only, keeping empty fields (",," is reported, not skipped).
std::vector<std::string_view> split_commas(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    out.push_back(detail::trim(
        line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

}  // namespace

std::vector<KeyPoint> parse_key_points(std::string_view text, std::string_view source) {
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
  detail::LineCursor cursor(text);
  std::string_view line;
  bool have_header = false;
  std::vector<KeyPoint> out;
  while (cursor.next(line)) {
    const std::string_view stripped = detail::trim(line);
    if (stripped.empty() || stripped.front() == '#') continue;
    const std::string where = fmt::format("line {}", cursor.line_number());
    const auto fields = split_commas(stripped);
    if (!have_header) {
      bool ok = fields.size() == kColumns.size();
      for (std::size_t i = 0; ok && i < fields.size(); ++i) ok = detail::to_lower(fields[i]) == kColumns[i];
      if (!ok)
        detail::fail(source, where, fmt::format("expected the header 'x,y,z,tx,ty,tz', got '{}'", stripped));
      have_header = true;
      continue;
    }
    if (fields.size() != kColumns.size()) {
      detail::fail(source, where,
                   fmt::format("{} column(s), expected 6 (x,y,z,tx,ty,tz): '{}'", fields.size(), stripped));
    }
    std::array<double, 6> v{};
    for (std::size_t i = 0; i < kColumns.size(); ++i) {
      if (!detail::parse_double(fields[i], v[i])) {
        detail::fail(source, where,
                     fmt::format("column '{}': expected a number, got '{}'", kColumns[i], fields[i]));
      }
      if (!std::isfinite(v[i])) {
        detail::fail(source, where,
                     fmt::format("column '{}': non-finite value '{}'", kColumns[i], fields[i]));
      }
    }
    out.push_back({{v[0], v[1], v[2]}, {v[3], v[4], v[5]}, cursor.line_number()});
  }
  if (!have_header) detail::fail(source, "", "no header line 'x,y,z,tx,ty,tz' (empty key-point file)");
  return out;
}

std::vector<KeyPoint> read_key_points(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw core::InputError(fmt::format("{}: cannot open the key-point file", path.string()));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parse_key_points(text, path.string());
}

std::string format_key_points(const std::vector<KeyPoint>& points, std::string_view comment) {
  std::string out;
  if (!comment.empty()) out += fmt::format("# {}\n", detail::single_line(comment));
  out += "x,y,z,tx,ty,tz\n";
  for (const KeyPoint& k : points) {
    out += fmt::format("{},{},{},{},{},{}\n", k.current.x(), k.current.y(), k.current.z(), k.target.x(),
                       k.target.y(), k.target.z());
  }
  return out;
}

}  // namespace softgrasp::cloud
