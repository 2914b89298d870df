// PCD v0.7 reader (DATA ascii, binary) and writer. Points are rows of
// FIELDS, each field SIZE bytes × COUNT values; only x, y, z are kept.

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <optional>

#include "cloud_parsing.hpp"
#include "softgrasp/core/checked_math.hpp"
#include "softgrasp/core/line_scanner.hpp"
#include "softgrasp/core/text.hpp"

namespace softgrasp::cloud::detail {

namespace {

struct PcdField {
  std::string name;
  std::size_t size = 4;
  char type = 'F';
  std::size_t count = 1;
  std::size_t offset = 0;  // byte offset in a binary point
  std::size_t column = 0;  // first token in an ascii line
};

enum class PcdData { kAscii, kBinary };

struct PcdHeader {
  std::vector<PcdField> fields;
  std::size_t points = 0;
  std::size_t point_bytes = 0;
  std::size_t point_tokens = 0;
  std::array<std::size_t, 3> xyz{};  // field indices
  PcdData data = PcdData::kAscii;
  std::size_t data_offset = 0;  // just past the DATA line
};

std::optional<std::size_t> find_field(const std::vector<PcdField>& fields, std::string_view name) {
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (fields[i].name == name) return i;
  }
  return std::nullopt;
}

double field_value(const PcdField& f, const char* p) {
  auto load = [p]<typename T>(T) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    return static_cast<double>(v);
  };
  return f.size == 8 ? load(double{}) : load(float{});
}

PcdHeader parse_header(core::LineScanner& s) {
  const std::string& source = s.file();
  PcdHeader header;
  std::vector<std::size_t> sizes;
  std::vector<char> types;
  std::vector<std::size_t> counts;
  std::optional<std::size_t> width;
  std::optional<std::size_t> height;
  std::optional<std::size_t> points;
  bool have_version = false;
  bool have_data = false;
  std::int64_t fields_line = 0;
  std::int64_t count_line = 0;
  std::int64_t points_line = 0;
  while (s.next()) {
    const auto tokens = s.tokens();
    const std::string key = core::to_lower(tokens[0]);
    auto one_count = [&](std::string_view what) {
      if (tokens.size() != 2) s.fail(fmt::format("{}: expected one non-negative integer", what));
      return static_cast<std::size_t>(s.count(1, what));
    };
    if (key == "version") {
      if (tokens.size() != 2 || (tokens[1] != "0.7" && tokens[1] != ".7")) {
        s.fail(fmt::format("unsupported PCD version {} (only v0.7 is read)",
                           core::quote_token(tokens.size() > 1 ? tokens[1] : std::string_view())));
      }
      have_version = true;
    } else if (key == "fields") {
      fields_line = s.line_number();
      for (std::size_t i = 1; i < tokens.size(); ++i) header.fields.push_back({std::string(tokens[i])});
    } else if (key == "size") {
      for (std::size_t i = 1; i < tokens.size(); ++i) {
        const auto v = core::parse_integer(tokens[i]);
        if (!v || (*v != 1 && *v != 2 && *v != 4 && *v != 8)) {
          s.fail(fmt::format("SIZE: expected 1, 2, 4 or 8, got {}", core::quote_token(tokens[i])));
        }
        sizes.push_back(static_cast<std::size_t>(*v));
      }
    } else if (key == "type") {
      for (std::size_t i = 1; i < tokens.size(); ++i) {
        if (tokens[i].size() != 1 || (tokens[i][0] != 'F' && tokens[i][0] != 'I' && tokens[i][0] != 'U')) {
          s.fail(fmt::format("TYPE: expected F, I or U, got {}", core::quote_token(tokens[i])));
        }
        types.push_back(tokens[i][0]);
      }
    } else if (key == "count") {
      count_line = s.line_number();
      for (std::size_t i = 1; i < tokens.size(); ++i) {
        const auto v = core::parse_integer(tokens[i]);
        if (!v || *v < 1) {
          s.fail(fmt::format("COUNT: expected a positive integer, got {}", core::quote_token(tokens[i])));
        }
        counts.push_back(static_cast<std::size_t>(*v));
      }
    } else if (key == "width") {
      if (points_line == 0) points_line = s.line_number();
      width = one_count("WIDTH");
    } else if (key == "height") {
      height = one_count("HEIGHT");
    } else if (key == "points") {
      points_line = s.line_number();
      points = one_count("POINTS");
    } else if (key == "viewpoint") {
      // The sensor pose; the cloud is taken as given in its own frame (an
      // explicit camera-to-mesh transform is an option of the target pipeline).
    } else if (key == "data") {
      if (tokens.size() != 2) s.fail("expected 'DATA ascii|binary'");
      const std::string kind = core::to_lower(tokens[1]);
      if (kind == "ascii") {
        header.data = PcdData::kAscii;
      } else if (kind == "binary") {
        header.data = PcdData::kBinary;
      } else if (kind == "binary_compressed") {
        s.fail(
            "DATA binary_compressed (LZF) is not supported; convert it first, e.g. "
            "'pcl_convert_pcd_ascii_binary in.pcd out.pcd 1' (1 = binary)");
      } else {
        s.fail(fmt::format("unknown DATA kind {} (expected ascii or binary)", core::quote_token(tokens[1])));
      }
      have_data = true;
      break;
    } else {
      s.fail(fmt::format("unknown PCD header keyword {}", core::quote_token(tokens[0])));
    }
  }
  if (!have_version) fail(source, "header", "no VERSION line (a PCD v0.7 file starts with VERSION 0.7)");
  if (!have_data) fail(source, "header", "no DATA line");
  header.data_offset = s.offset();
  if (header.fields.empty()) fail(source, "header", "no FIELDS");
  if (sizes.size() != header.fields.size()) {
    fail(source, "header", fmt::format("SIZE has {} entries, FIELDS {}", sizes.size(), header.fields.size()));
  }
  if (types.size() != header.fields.size()) {
    fail(source, "header", fmt::format("TYPE has {} entries, FIELDS {}", types.size(), header.fields.size()));
  }
  if (counts.empty()) counts.assign(header.fields.size(), 1);  // COUNT is optional
  if (counts.size() != header.fields.size()) {
    fail(source, "header",
         fmt::format("COUNT has {} entries, FIELDS {}", counts.size(), header.fields.size()));
  }
  if (!width) fail(source, "header", "no WIDTH");
  if (!height) height = 1;
  const auto grid = core::checked_mul(*width, *height);
  if (!grid) {
    s.fail_at(points_line,
              fmt::format("WIDTH × HEIGHT = {} × {} is more points than any file holds", *width, *height));
  }
  if (points && *points != *grid) {
    fail(source, "header",
         fmt::format("POINTS {} differs from WIDTH × HEIGHT = {} × {}", *points, *width, *height));
  }
  header.points = points.value_or(*grid);
  // Sizes from the header are checked before they are used: a COUNT that
  // made the size of a point wrap around would have points read far outside
  // the data, or the size check below skipped. A binary point never spans
  // more than the data after the header.
  const std::size_t data_bytes = s.remaining();
  const bool binary = header.data == PcdData::kBinary;
  for (std::size_t i = 0; i < header.fields.size(); ++i) {
    PcdField& f = header.fields[i];
    f.size = sizes[i];
    f.type = types[i];
    f.count = counts[i];
    f.offset = header.point_bytes;
    f.column = header.point_tokens;
    const auto field_bytes = core::checked_mul(f.size, f.count);
    const auto point_bytes = field_bytes ? core::checked_add(header.point_bytes, *field_bytes) : std::nullopt;
    const auto point_tokens = core::checked_add(header.point_tokens, f.count);
    if (!point_bytes || !point_tokens || (binary && header.points > 0 && *point_bytes > data_bytes)) {
      s.fail_at(count_line != 0 ? count_line : fields_line,
                fmt::format("COUNT of field {} is {}: {} (wrong COUNT?)", core::quote_token(f.name), f.count,
                            point_bytes && point_tokens
                                ? fmt::format("a point of {} bytes is larger than the {} of data",
                                              *point_bytes, core::bytes_text(data_bytes))
                                : std::string("a point would have 2^64 bytes or values or more")));
    }
    header.point_bytes = *point_bytes;
    header.point_tokens = *point_tokens;
  }
  static constexpr std::array<const char*, 3> kAxes{"x", "y", "z"};
  for (std::size_t a = 0; a < 3; ++a) {
    const auto idx = find_field(header.fields, kAxes[a]);
    if (!idx) s.fail_at(fields_line, fmt::format("FIELDS has no '{}'", kAxes[a]));
    const PcdField& f = header.fields[*idx];
    if (f.type != 'F' || (f.size != 4 && f.size != 8) || f.count != 1) {
      fail(source, "header",
           fmt::format("field '{}' must be TYPE F, SIZE 4 or 8, COUNT 1 (got {} {} {})", kAxes[a], f.type,
                       f.size, f.count));
    }
    header.xyz[a] = *idx;
  }
  return header;
}

/// The text body, read on from the header's scanner (so line numbers are the file's).
PointCloud parse_ascii(core::LineScanner& s, const PcdHeader& header, const CloudReadOptions& options) {
  // A corrupt WIDTH must not reserve more than the file can hold: a point
  // line of k values has at least 2k - 1 bytes.
  PointSink sink(s.file(), options.non_finite,
                 std::min(header.points, s.remaining() / (2 * header.point_tokens - 1)));
  const auto fail_here = [&](std::string_view what) { s.fail(what); };
  std::size_t read = 0;
  while (s.next()) {
    if (read == header.points) s.fail(fmt::format("more point lines than POINTS = {}", header.points));
    const auto tokens = s.tokens();
    if (tokens.size() != header.point_tokens) {
      s.fail(fmt::format("{} values, FIELDS/COUNT declare {}", tokens.size(), header.point_tokens));
    }
    std::array<double, 3> xyz{};
    for (std::size_t a = 0; a < 3; ++a) {
      const PcdField& f = header.fields[header.xyz[a]];
      const auto value = core::parse_real(tokens[f.column]);
      if (!value) {
        s.fail(fmt::format("field '{}': expected a number, got {}", f.name,
                           core::quote_token(tokens[f.column])));
      }
      // A SIZE 4 field holds a float: the same value a binary file would.
      xyz[a] = f.size == 4 ? static_cast<float>(*value) : *value;
    }
    sink.add(xyz[0], xyz[1], xyz[2], fail_here);
    ++read;
  }
  if (read != header.points) {
    fail(s.file(), "data",
         fmt::format("{} point lines, POINTS declares {} (truncated?)", read, header.points));
  }
  return sink.finish();
}

PointCloud parse_binary(std::string_view bytes, std::string_view source, const PcdHeader& header,
                        const CloudReadOptions& options) {
  // point_bytes >= 1 (SIZE >= 1, COUNT >= 1, no wrap-around: parse_header).
  const std::size_t available = bytes.size() - header.data_offset;
  if (available / header.point_bytes < header.points) {
    const auto needed = core::checked_mul(header.points, header.point_bytes);
    fail(source, "binary data",
         fmt::format("{} bytes for {} points of {} bytes each ({} needed; truncated?)", available,
                     header.points, header.point_bytes,
                     needed ? fmt::format("{}", *needed) : std::string("2^64 or more")));
  }
  if (const std::size_t extra = available - header.points * header.point_bytes; extra > 0) {
    fail(
        source, "binary data",
        fmt::format("{} byte(s) after the {} points of {} bytes the header declares (wrong POINTS or COUNT?)",
                    extra, header.points, header.point_bytes));
  }
  PointSink sink(source, options.non_finite, header.points);
  const char* base = bytes.data() + header.data_offset;
  for (std::size_t i = 0; i < header.points; ++i) {
    const char* p = base + i * header.point_bytes;
    std::array<double, 3> xyz{};
    for (std::size_t a = 0; a < 3; ++a) {
      const PcdField& f = header.fields[header.xyz[a]];
      xyz[a] = field_value(f, p + f.offset);
    }
    sink.add(xyz[0], xyz[1], xyz[2],
             [&](std::string_view what) { fail(source, fmt::format("point {}", i), what); });
  }
  return sink.finish();
}

}  // namespace

PointCloud parse_pcd(std::string_view bytes, std::string_view source, const CloudReadOptions& options) {
  if (bytes.empty()) return PointSink(source, options.non_finite, 0).finish();
  core::LineScanner s(bytes, std::string(source), {.comment = '#'});
  const PcdHeader header = parse_header(s);
  return header.data == PcdData::kAscii ? parse_ascii(s, header, options)
                                        : parse_binary(bytes, source, header, options);
}

std::string encode_pcd(const Eigen::Matrix3Xd& points, const CloudWriteOptions& options) {
  const int size = options.double_precision ? 8 : 4;
  std::string out = "# .PCD v0.7 - Point Cloud Data file format\n";
  if (!options.comment.empty()) out += fmt::format("# {}\n", single_line(options.comment));
  out += fmt::format(
      "VERSION 0.7\nFIELDS x y z\nSIZE {0} {0} {0}\nTYPE F F F\nCOUNT 1 1 1\nWIDTH {1}\nHEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS {1}\nDATA {2}\n",
      size, points.cols(), options.binary ? "binary" : "ascii");
  append_points(out, points, options.binary, options.double_precision);
  return out;
}

}  // namespace softgrasp::cloud::detail
