#include "softgrasp/cloud/key_points.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>

#include "cloud_parsing.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/core/line_scanner.hpp"
#include "softgrasp/core/text.hpp"

namespace softgrasp::cloud {

namespace {

constexpr std::array<std::string_view, 6> kColumns{"x", "y", "z", "tx", "ty", "tz"};

}  // namespace

std::vector<KeyPoint> parse_key_points(std::string_view text, std::string_view source) {
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
  // Commas only (a field may hold spaces), empty fields kept: ",," is reported, not skipped.
  core::LineScanner s(text, std::string(source), {.comment = '#', .fields = core::Fields::kCommas});
  bool have_header = false;
  std::vector<KeyPoint> out;
  while (s.next()) {
    const auto fields = s.tokens();
    const std::string line = core::quote_token(core::trim(s.line()));
    if (!have_header) {
      bool ok = fields.size() == kColumns.size();
      for (std::size_t i = 0; ok && i < fields.size(); ++i) ok = core::to_lower(fields[i]) == kColumns[i];
      if (!ok) s.fail(fmt::format("expected the header 'x,y,z,tx,ty,tz', got {}", line));
      have_header = true;
      continue;
    }
    if (fields.size() != kColumns.size()) {
      s.fail(fmt::format("{} column(s), expected 6 (x,y,z,tx,ty,tz): {}", fields.size(), line));
    }
    std::array<double, 6> v{};
    for (std::size_t i = 0; i < kColumns.size(); ++i) {
      const auto value = core::parse_real(fields[i]);
      if (!value) {
        s.fail(
            fmt::format("column '{}': expected a number, got {}", kColumns[i], core::quote_token(fields[i])));
      }
      if (!std::isfinite(*value)) {
        s.fail(fmt::format("column '{}': non-finite value {}", kColumns[i], core::quote_token(fields[i])));
      }
      v[i] = *value;
    }
    out.push_back({{v[0], v[1], v[2]}, {v[3], v[4], v[5]}, static_cast<int>(s.line_number())});
  }
  if (!have_header) s.fail_file("no header line 'x,y,z,tx,ty,tz' (empty key-point file)");
  return out;
}

std::vector<KeyPoint> read_key_points(const std::filesystem::path& path) {
  return parse_key_points(core::read_file(path, "key-point file", kMaxKeyPointFileBytes), path.string());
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
