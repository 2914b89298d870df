#pragma once
// The key-point target file (IOK input): CSV with the header
//   x,y,z,tx,ty,tz
// then one row per key point: where it is now (x, y, z) and where it must
// go (tx, ty, tz), metres, mesh frame. Blank lines and lines starting with
// '#' are ignored (also before the header); spaces around values are
// allowed; a UTF-8 byte-order mark is skipped. Every error is a core::InputError
// naming the file, the line and the column, e.g.
//   "keys.csv: line 4: column 'ty': expected a number, got 'abc'".

#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "softgrasp/core/error.hpp"

namespace softgrasp::cloud {

struct KeyPoint {
  /// Current position (m, mesh frame): picks the feature point.
  Eigen::Vector3d current = Eigen::Vector3d::Zero();
  /// Target position (m, mesh frame).
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  /// 1-based line in the file (0 if not from a file).
  int line = 0;
};

/// The largest key-point file read_key_points accepts: 1 MiB, ~15,000 rows.
/// Every key point maps to a surface node of its own (or is merged), and
/// the mapping looks at every feature point for every row.
inline constexpr std::size_t kMaxKeyPointFileBytes = std::size_t{1} << 20;

/// Parses CSV text; `source` names it in messages. A file with a header and
/// no rows gives an empty list (the target builder rejects it).
[[nodiscard]] std::vector<KeyPoint> parse_key_points(std::string_view text, std::string_view source);

/// Reads a key-point CSV file.
[[nodiscard]] std::vector<KeyPoint> read_key_points(const std::filesystem::path& path);

/// The CSV text for `points` (shortest round-trip numbers), with an optional
/// leading '#' comment.
[[nodiscard]] std::string format_key_points(const std::vector<KeyPoint>& points,
                                            std::string_view comment = {});

}  // namespace softgrasp::cloud
