// TetGen .node/.ele reader.
//
// .node: "<#points> <dimension = 3> <#attributes> <boundary markers 0|1>",
//        then "<index> <x> <y> <z> [attributes] [marker]" per point.
// .ele:  "<#tetrahedra> <nodes per tet = 4> <#attributes>",
//        then "<index> <n1> <n2> <n3> <n4> [attributes]" per tetrahedron.
// '#' starts a comment anywhere; blank lines are ignored. Indices may start
// at 0 or 1 (tetgen -z); the point indices are the node tags and the .ele
// refers to them, so either works. TetGen writes its tetrahedra with
// det[x1-x0, x2-x0, x3-x0] < 0; such a file is reordered to positive
// orientation (validate_mesh, accept_uniform_negative_orientation).

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/core/line_scanner.hpp"
#include "softgrasp/core/text.hpp"
#include "softgrasp/fem/mesh_checks.hpp"
#include "softgrasp/fem/mesh_io.hpp"

namespace softgrasp::fem {

namespace {

using core::LineScanner;

void expect_no_more(LineScanner& s, std::int64_t count, std::string_view what) {
  if (s.next()) {
    s.fail(fmt::format("unexpected data after the {} {} the header announces (wrong count?)", count, what));
  }
}

void next_entry(LineScanner& s, std::string_view what, std::int64_t expected, std::int64_t read) {
  if (!s.next()) {
    s.fail(fmt::format("end of file after {} of the {} {} the header announces (truncated file?)", read,
                       expected, what));
  }
}

std::optional<std::int64_t> integral(double value) {
  if (!(std::abs(value) < 9e15) || std::floor(value) != value) return std::nullopt;
  return static_cast<std::int64_t>(value);
}

}  // namespace

TetMesh read_tetgen(const std::filesystem::path& node_or_ele_path) {
  std::filesystem::path node_path = node_or_ele_path;
  std::filesystem::path ele_path = node_or_ele_path;
  const std::string ext = node_or_ele_path.extension().string();
  std::string lower = ext;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  const bool upper = ext == ".NODE" || ext == ".ELE";
  if (lower == ".node") {
    ele_path.replace_extension(upper ? ".ELE" : ".ele");
  } else if (lower == ".ele") {
    node_path.replace_extension(upper ? ".NODE" : ".node");
  } else {
    throw core::InputError(
        fmt::format("{}: a TetGen mesh is a .node/.ele pair; expected a path ending in .node or .ele",
                    node_or_ele_path.string()));
  }

  const std::string node_text = core::read_file(node_path, "TetGen node file", kMaxMeshFileBytes);
  const std::string ele_text = core::read_file(ele_path, "TetGen element file", kMaxMeshFileBytes);
  return parse_tetgen(node_text, node_path.string(), ele_text, ele_path.string());
}

TetMesh parse_tetgen(std::string_view node_text, const std::string& node_source, std::string_view ele_text,
                     const std::string& ele_source) {
  TetMesh mesh;
  MeshSourceMap where;
  where.node_file = node_source;
  where.tet_file = ele_source;
  mesh.source = ele_source;
  const std::string node_name = std::filesystem::path(node_source).filename().string();

  // .node
  LineScanner s(node_text, node_source, {.comment = '#'});
  if (!s.next()) s.fail_file("empty TetGen .node file (no header line)");
  s.expect_size(4, "header: #points, dimension, #attributes, #boundary markers");
  const std::int64_t dimension = s.integer(1, "dimension");
  const std::int64_t num_attributes = s.count(2, "number of attributes");
  const std::int64_t num_markers = s.integer(3, "number of boundary markers");
  if (dimension != 3) s.fail(fmt::format("dimension must be 3, found {}", dimension));
  if (num_markers != 0 && num_markers != 1) {
    s.fail(fmt::format("number of boundary markers must be 0 or 1, found {}", num_markers));
  }
  const std::size_t point_values =
      4 + static_cast<std::size_t>(num_attributes) + static_cast<std::size_t>(num_markers);
  // Each point line holds point_values values: at least 2 bytes each.
  const std::int64_t num_points = s.count(0, "number of points", 2 * point_values);
  mesh.nodes.resize(3, static_cast<Eigen::Index>(num_points));
  mesh.node_tags.reserve(static_cast<std::size_t>(num_points));
  where.node_lines.reserve(static_cast<std::size_t>(num_points));
  for (std::int64_t i = 0; i < num_points; ++i) {
    next_entry(s, "points", num_points, i);
    s.expect_size(point_values, fmt::format("index, x, y, z, {} attributes, {} boundary marker",
                                            num_attributes, num_markers));
    const Tag tag = s.integer(0, "point index");
    const auto col = static_cast<Eigen::Index>(i);
    mesh.nodes(0, col) = s.real(1, fmt::format("x coordinate of point {}", tag));
    mesh.nodes(1, col) = s.real(2, fmt::format("y coordinate of point {}", tag));
    mesh.nodes(2, col) = s.real(3, fmt::format("z coordinate of point {}", tag));
    for (std::size_t k = 4; k < 4 + static_cast<std::size_t>(num_attributes); ++k) {
      static_cast<void>(s.real(k, "point attribute"));
    }
    if (num_markers == 1) {
      const std::int64_t marker = s.integer(point_values - 1, "boundary marker");
      if (marker != 0)
        mesh.node_groups[fmt::format("boundary_marker_{}", marker)].push_back(static_cast<Index>(i));
    }
    mesh.node_tags.push_back(tag);
    where.node_lines.push_back(s.line_number());
  }
  expect_no_more(s, num_points, "points");

  // Tags -> index (duplicates are reported by validate_mesh with both lines,
  // but resolving .ele references needs a unique answer first).
  build_node_lookup(mesh);
  for (std::size_t i = 1; i < mesh.nodes_by_tag.size(); ++i) {
    const auto a = static_cast<std::size_t>(mesh.nodes_by_tag[i - 1]);
    const auto b = static_cast<std::size_t>(mesh.nodes_by_tag[i]);
    if (mesh.node_tags[a] == mesh.node_tags[b]) {
      throw core::InputError(fmt::format(
          "{}:{}: point {}: duplicate point index {}; point {} (line {}) has the same index", where.node_file,
          where.node_lines[b], mesh.node_tags[b], mesh.node_tags[b], mesh.node_tags[a], where.node_lines[a]));
    }
  }

  // .ele
  LineScanner e(ele_text, ele_source, {.comment = '#'});
  if (!e.next()) e.fail_file("empty TetGen .ele file (no header line)");
  e.expect_size(3, "header: #tetrahedra, nodes per tetrahedron, #attributes");
  const std::int64_t nodes_per_tet = e.integer(1, "nodes per tetrahedron");
  const std::int64_t num_tet_attributes = e.count(2, "number of attributes");
  if (nodes_per_tet != 4) {
    e.fail(
        fmt::format("{}-node tetrahedra are not supported (only 4-node tetrahedra; run tetgen without -o2)",
                    nodes_per_tet));
  }
  const std::size_t tet_values = 5 + static_cast<std::size_t>(num_tet_attributes);
  const std::int64_t num_tets = e.count(0, "number of tetrahedra", 2 * tet_values);
  mesh.tets.reserve(static_cast<std::size_t>(num_tets));
  mesh.tet_tags.reserve(static_cast<std::size_t>(num_tets));
  where.tet_lines.reserve(static_cast<std::size_t>(num_tets));
  for (std::int64_t i = 0; i < num_tets; ++i) {
    next_entry(e, "tetrahedra", num_tets, i);
    e.expect_size(tet_values, fmt::format("index, 4 point indices, {} attributes", num_tet_attributes));
    const Tag tag = e.integer(0, "tetrahedron index");
    std::array<Index, 4> tet{};
    for (std::size_t k = 0; k < 4; ++k) {
      const Tag node_tag = e.integer(1 + k, "point index");
      const auto node = mesh.node_index(node_tag);
      if (!node) {
        e.fail(fmt::format("element {} references point {}, which is not in {}", tag, node_tag, node_name));
      }
      tet[k] = *node;
    }
    for (std::size_t k = 5; k < tet_values; ++k) static_cast<void>(e.real(k, "tetrahedron attribute"));
    if (num_tet_attributes > 0) {
      if (const auto region = integral(e.real(5, "region attribute"))) {
        auto& members = mesh.node_groups[fmt::format("region_{}", *region)];
        members.insert(members.end(), tet.begin(), tet.end());
      }
    }
    mesh.tets.push_back(tet);
    mesh.tet_tags.push_back(tag);
    where.tet_lines.push_back(e.line_number());
  }
  expect_no_more(e, num_tets, "tetrahedra");

  validate_mesh(mesh, MeshValidationOptions{}, where);
  return mesh;
}

}  // namespace softgrasp::fem
