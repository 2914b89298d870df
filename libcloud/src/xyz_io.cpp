// XYZ text clouds: "x y z [more columns]" per line, whitespace and/or
// commas between values, '#' comments.

#include <array>

#include "cloud_parsing.hpp"

namespace softgrasp::cloud::detail {

PointCloud parse_xyz(std::string_view bytes, std::string_view source, const CloudReadOptions& options) {
  LineCursor cursor(bytes);
  std::string_view line;
  // A rough size hint: ~30 bytes per line.
  PointSink sink(source, options.non_finite, bytes.size() / 30);
  while (cursor.next(line)) {
    const std::size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    if (trim(line).empty()) continue;
    const int line_no = cursor.line_number();
    const std::string where = fmt::format("line {}", line_no);
    const auto tokens = split_fields(line, /*commas=*/true);
    if (tokens.size() < 3) {
      fail(source, where,
           fmt::format("expected at least 3 numbers (x y z), got {} value(s): '{}'", tokens.size(),
                       trim(line)));
    }
    std::array<double, 3> xyz{};
    static constexpr std::array<const char*, 3> kAxes{"x", "y", "z"};
    for (std::size_t a = 0; a < 3; ++a) {
      if (!parse_double(tokens[a], xyz[a])) {
        fail(source, where,
             fmt::format("column {} ({}): expected a number, got '{}' (a header line must start with '#')",
                         a + 1, kAxes[a], tokens[a]));
      }
    }
    sink.add(xyz[0], xyz[1], xyz[2], [&] { return fmt::format("line {}", line_no); });
  }
  return sink.finish();
}

std::string encode_xyz(const Eigen::Matrix3Xd& points, const CloudWriteOptions& options) {
  std::string out;
  if (!options.comment.empty()) out += fmt::format("# {}\n", single_line(options.comment));
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    out += fmt::format("{} {} {}\n", format_coordinate(points(0, i), options.double_precision),
                       format_coordinate(points(1, i), options.double_precision),
                       format_coordinate(points(2, i), options.double_precision));
  }
  return out;
}

}  // namespace softgrasp::cloud::detail
