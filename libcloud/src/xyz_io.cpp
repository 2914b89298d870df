// XYZ text clouds: "x y z [more columns]" per line, whitespace and/or
// commas between values, '#' comments.

#include <array>

#include "cloud_parsing.hpp"
#include "softgrasp/core/line_scanner.hpp"
#include "softgrasp/core/text.hpp"

namespace softgrasp::cloud::detail {

PointCloud parse_xyz(std::string_view bytes, std::string_view source, const CloudReadOptions& options) {
  core::LineScanner s(bytes, std::string(source),
                      {.comment = '#', .fields = core::Fields::kWhitespaceOrCommas});
  // A rough size hint: ~30 bytes per line.
  PointSink sink(source, options.non_finite, bytes.size() / 30);
  const auto fail_here = [&](std::string_view what) { s.fail(what); };
  while (s.next()) {
    const auto tokens = s.tokens();
    if (tokens.size() < 3) {
      s.fail(fmt::format("expected at least 3 numbers (x y z), got {} value(s): {}", tokens.size(),
                         core::quote_token(core::trim(s.line()))));
    }
    std::array<double, 3> xyz{};
    static constexpr std::array<const char*, 3> kAxes{"x", "y", "z"};
    for (std::size_t a = 0; a < 3; ++a) {
      const auto value = core::parse_real(tokens[a]);
      if (!value) {
        s.fail(fmt::format("column {} ({}): expected a number, got {} (a header line must start with '#')",
                           a + 1, kAxes[a], core::quote_token(tokens[a])));
      }
      xyz[a] = *value;
    }
    sink.add(xyz[0], xyz[1], xyz[2], fail_here);
  }
  return sink.finish();
}

std::string encode_xyz(const Eigen::Matrix3Xd& points, const CloudWriteOptions& options) {
  std::string out;
  if (!options.comment.empty()) out += fmt::format("# {}\n", single_line(options.comment));
  append_points(out, points, /*binary=*/false, options.double_precision);
  return out;
}

}  // namespace softgrasp::cloud::detail
