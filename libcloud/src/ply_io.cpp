// PLY reader (ascii, binary_little_endian) and writer. Only vertex x, y, z
// are kept; every other property and element is parsed just far enough to
// be skipped (binary lists must be walked to find where the next item starts).

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <optional>

#include "cloud_parsing.hpp"
#include "softgrasp/core/line_scanner.hpp"
#include "softgrasp/core/text.hpp"

namespace softgrasp::cloud::detail {

namespace {

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

std::optional<PlyType> ply_type(std::string_view name) {
  if (name == "char" || name == "int8") return PlyType::kInt8;
  if (name == "uchar" || name == "uint8") return PlyType::kUint8;
  if (name == "short" || name == "int16") return PlyType::kInt16;
  if (name == "ushort" || name == "uint16") return PlyType::kUint16;
  if (name == "int" || name == "int32") return PlyType::kInt32;
  if (name == "uint" || name == "uint32") return PlyType::kUint32;
  if (name == "float" || name == "float32") return PlyType::kFloat32;
  if (name == "double" || name == "float64") return PlyType::kFloat64;
  return std::nullopt;
}

std::size_t ply_size(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 0;
}

template <typename T>
T load(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

double ply_value(PlyType t, const char* p) {
  switch (t) {
    case PlyType::kInt8:
      return load<std::int8_t>(p);
    case PlyType::kUint8:
      return load<std::uint8_t>(p);
    case PlyType::kInt16:
      return load<std::int16_t>(p);
    case PlyType::kUint16:
      return load<std::uint16_t>(p);
    case PlyType::kInt32:
      return load<std::int32_t>(p);
    case PlyType::kUint32:
      return load<std::uint32_t>(p);
    case PlyType::kFloat32:
      return load<float>(p);
    case PlyType::kFloat64:
      return load<double>(p);
  }
  return 0.0;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;  // scalar type, or item type of a list
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;

  /// The fewest bytes one item takes: binary, its scalars and list counts;
  /// ascii, one value and a separator per property but the last.
  [[nodiscard]] std::size_t min_item_bytes(bool binary) const {
    std::size_t n = 0;
    for (const PlyProperty& p : properties) n += binary ? ply_size(p.is_list ? p.count_type : p.type) : 2;
    return binary || n == 0 ? n : n - 1;
  }
};

/// At most `count` items, and no more than `data_bytes` can hold: what a
/// reader may reserve for an element whatever its header says.
std::size_t reservation(const PlyElement& element, bool binary, std::size_t data_bytes) {
  const std::size_t per_item = std::max<std::size_t>(element.min_item_bytes(binary), 1);
  return std::min(element.count, data_bytes / per_item);
}

enum class PlyEncoding { kAscii, kBinaryLittleEndian };

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::kAscii;
  std::vector<PlyElement> elements;
  int vertex_element = -1;
  std::array<int, 3> xyz{-1, -1, -1};  // property indices of x, y, z in the vertex element
  std::size_t data_offset = 0;         // just past the end_header line
};

PlyHeader parse_header(core::LineScanner& s) {
  const std::string& source = s.file();
  constexpr std::string_view kNotPly = "not a PLY file (the first line must be 'ply')";
  if (!s.next()) s.fail_file(kNotPly);
  if (s.line_number() != 1 || s.size() != 1 || s.tokens()[0] != "ply") s.fail(kNotPly);
  PlyHeader header;
  bool have_format = false;
  bool ended = false;
  while (s.next()) {
    const auto tokens = s.tokens();
    const std::string_view key = tokens[0];
    if (key == "comment" || key == "obj_info") continue;
    if (key == "end_header") {
      ended = true;
      break;
    }
    if (key == "format") {
      if (tokens.size() != 3) s.fail("expected 'format <ascii|binary_little_endian> 1.0'");
      if (tokens[1] == "ascii") {
        header.encoding = PlyEncoding::kAscii;
      } else if (tokens[1] == "binary_little_endian") {
        header.encoding = PlyEncoding::kBinaryLittleEndian;
      } else if (tokens[1] == "binary_big_endian") {
        s.fail("binary_big_endian PLY is not supported (use ascii or binary_little_endian)");
      } else {
        s.fail(fmt::format("unknown PLY format {}", core::quote_token(tokens[1])));
      }
      have_format = true;
    } else if (key == "element") {
      if (tokens.size() != 3) s.fail("expected 'element <name> <count>'");
      const std::int64_t count =
          s.count(2, fmt::format("the count of element {}", core::quote_token(tokens[1])));
      header.elements.push_back({std::string(tokens[1]), static_cast<std::size_t>(count), {}});
    } else if (key == "property") {
      if (header.elements.empty()) s.fail("'property' before any 'element'");
      PlyProperty prop;
      if (tokens.size() == 5 && tokens[1] == "list") {
        const auto ct = ply_type(tokens[2]);
        const auto it = ply_type(tokens[3]);
        if (!ct || !it)
          s.fail(fmt::format("unknown PLY type in {}", core::quote_token(core::trim(s.line()))));
        if (*ct == PlyType::kFloat32 || *ct == PlyType::kFloat64)
          s.fail("a list count must have an integer type");
        prop = {std::string(tokens[4]), *it, true, *ct};
      } else if (tokens.size() == 3) {
        const auto t = ply_type(tokens[1]);
        if (!t) s.fail(fmt::format("unknown PLY type {}", core::quote_token(tokens[1])));
        prop = {std::string(tokens[2]), *t, false, PlyType::kUint8};
      } else {
        s.fail("expected 'property <type> <name>' or 'property list <type> <type> <name>'");
      }
      header.elements.back().properties.push_back(prop);
    } else {
      s.fail(fmt::format("unknown PLY header keyword {}", core::quote_token(key)));
    }
  }
  if (!ended) fail(source, "header", "no 'end_header' line");
  if (!have_format) fail(source, "header", "no 'format' line");
  header.data_offset = s.offset();
  for (std::size_t e = 0; e < header.elements.size(); ++e) {
    if (header.elements[e].name == "vertex") header.vertex_element = static_cast<int>(e);
  }
  if (header.vertex_element < 0) fail(source, "header", "no 'element vertex'");
  const PlyElement& vertex = header.elements[static_cast<std::size_t>(header.vertex_element)];
  static constexpr std::array<const char*, 3> kAxes{"x", "y", "z"};
  for (std::size_t a = 0; a < 3; ++a) {
    for (std::size_t p = 0; p < vertex.properties.size(); ++p) {
      if (vertex.properties[p].name == kAxes[a]) header.xyz[a] = static_cast<int>(p);
    }
    if (header.xyz[a] < 0)
      fail(source, "header", fmt::format("element vertex has no property '{}'", kAxes[a]));
    const PlyProperty& prop = vertex.properties[static_cast<std::size_t>(header.xyz[a])];
    if (prop.is_list || (prop.type != PlyType::kFloat32 && prop.type != PlyType::kFloat64)) {
      fail(source, "header", fmt::format("vertex property '{}' must be a float or double scalar", kAxes[a]));
    }
  }
  return header;
}

/// The text body, read on from the header's scanner (so line numbers are the file's).
PointCloud parse_ascii(core::LineScanner& s, const PlyHeader& header, const CloudReadOptions& options) {
  const PlyElement& vertex = header.elements[static_cast<std::size_t>(header.vertex_element)];
  PointSink sink(s.file(), options.non_finite, reservation(vertex, false, s.remaining()));
  const auto fail_here = [&](std::string_view what) { s.fail(what); };
  // Every element is walked (one line per item), so that data after the
  // last one is found.
  for (std::size_t e = 0; e < header.elements.size(); ++e) {
    const PlyElement& element = header.elements[e];
    for (std::size_t i = 0; i < element.count; ++i) {
      if (!s.next()) {
        fail(s.file(), "data",
             fmt::format("the file ends after {} of {} {} lines (truncated?)", i, element.count,
                         core::quote_token(element.name)));
      }
      if (e != static_cast<std::size_t>(header.vertex_element)) continue;
      const auto tokens = s.tokens();
      std::array<double, 3> xyz{};
      std::size_t t = 0;
      for (std::size_t p = 0; p < element.properties.size(); ++p) {
        const PlyProperty& prop = element.properties[p];
        if (t >= tokens.size()) {
          s.fail(fmt::format("vertex {}: too few values for the {} declared properties", i,
                             element.properties.size()));
        }
        if (prop.is_list) {
          const auto n = core::parse_integer(tokens[t]);
          if (!n || *n < 0) {
            s.fail(fmt::format("vertex {}: list {}: expected a count, got {}", i,
                               core::quote_token(prop.name), core::quote_token(tokens[t])));
          }
          t += 1 + static_cast<std::size_t>(*n);
          continue;
        }
        for (std::size_t a = 0; a < 3; ++a) {
          if (header.xyz[a] != static_cast<int>(p)) continue;
          const auto value = core::parse_real(tokens[t]);
          if (!value) {
            s.fail(fmt::format("vertex {}: property '{}': expected a number, got {}", i, prop.name,
                               core::quote_token(tokens[t])));
          }
          // A float property holds a float: the same value a binary file would.
          xyz[a] = prop.type == PlyType::kFloat32 ? static_cast<float>(*value) : *value;
        }
        ++t;
      }
      if (t != tokens.size())
        s.fail(fmt::format("vertex {}: {} values, the header declares {}", i, tokens.size(), t));
      sink.add(xyz[0], xyz[1], xyz[2], fail_here);
    }
  }
  if (s.next()) {
    const PlyElement& last = header.elements.back();
    s.fail(fmt::format("data after the {} {} items the header declares (wrong element count?)", last.count,
                       core::quote_token(last.name)));
  }
  return sink.finish();
}

PointCloud parse_binary(std::string_view bytes, std::string_view source, const PlyHeader& header,
                        const CloudReadOptions& options) {
  std::size_t pos = header.data_offset;
  const PlyElement& vertex = header.elements[static_cast<std::size_t>(header.vertex_element)];
  PointSink sink(source, options.non_finite, reservation(vertex, true, bytes.size() - pos));
  auto need = [&](std::size_t n, const PlyElement& element, std::size_t i) {
    if (bytes.size() - pos < n) {
      fail(source, "binary data",
           fmt::format("ends inside {} {} of {} (truncated? {} bytes after the header)",
                       core::name_text(element.name), i, element.count, bytes.size() - header.data_offset));
    }
  };
  // Every element is walked, so that data after the last one is found.
  for (std::size_t e = 0; e < header.elements.size(); ++e) {
    const PlyElement& element = header.elements[e];
    const bool is_vertex = e == static_cast<std::size_t>(header.vertex_element);
    for (std::size_t i = 0; i < element.count; ++i) {
      std::array<double, 3> xyz{};
      for (std::size_t p = 0; p < element.properties.size(); ++p) {
        const PlyProperty& prop = element.properties[p];
        if (prop.is_list) {
          need(ply_size(prop.count_type), element, i);
          const double n = ply_value(prop.count_type, bytes.data() + pos);
          pos += ply_size(prop.count_type);
          if (n < 0)
            fail(source, "binary data",
                 fmt::format("{} {}: negative list count", core::quote_token(element.name), i));
          const std::size_t skip = static_cast<std::size_t>(n) * ply_size(prop.type);
          need(skip, element, i);
          pos += skip;
          continue;
        }
        need(ply_size(prop.type), element, i);
        if (is_vertex) {
          for (std::size_t a = 0; a < 3; ++a) {
            if (header.xyz[a] == static_cast<int>(p)) xyz[a] = ply_value(prop.type, bytes.data() + pos);
          }
        }
        pos += ply_size(prop.type);
      }
      if (is_vertex) {
        sink.add(xyz[0], xyz[1], xyz[2],
                 [&](std::string_view what) { fail(source, fmt::format("vertex {}", i), what); });
      }
    }
  }
  if (pos != bytes.size()) {
    const PlyElement& last = header.elements.back();
    fail(source, "binary data",
         fmt::format("{} byte(s) after the last element ({}, {} items the header declares; wrong count?)",
                     bytes.size() - pos, core::quote_token(last.name), last.count));
  }
  return sink.finish();
}

}  // namespace

PointCloud parse_ply(std::string_view bytes, std::string_view source, const CloudReadOptions& options) {
  if (bytes.empty()) return PointSink(source, options.non_finite, 0).finish();
  core::LineScanner s(bytes, std::string(source));
  const PlyHeader header = parse_header(s);
  return header.encoding == PlyEncoding::kAscii ? parse_ascii(s, header, options)
                                                : parse_binary(bytes, source, header, options);
}

std::string encode_ply(const Eigen::Matrix3Xd& points, const CloudWriteOptions& options) {
  const char* type = options.double_precision ? "double" : "float";
  std::string out = fmt::format("ply\nformat {} 1.0\n", options.binary ? "binary_little_endian" : "ascii");
  if (!options.comment.empty()) out += fmt::format("comment {}\n", single_line(options.comment));
  out += fmt::format("element vertex {}\nproperty {} x\nproperty {} y\nproperty {} z\nend_header\n",
                     points.cols(), type, type, type);
  append_points(out, points, options.binary, options.double_precision);
  return out;
}

}  // namespace softgrasp::cloud::detail
