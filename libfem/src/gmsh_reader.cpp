// Gmsh MSH 2.2 and 4.1 ASCII reader.
//
// Reads $MeshFormat, $PhysicalNames, $Entities (4.1), $Nodes and $Elements;
// every other section ($NodeData, $Periodic, $Comments, ...) is skipped.
// Element type 4 (4-node tetrahedron) makes the mesh; types 15 (point),
// 1 (line) and 2 (triangle) only contribute physical-group membership; any
// other type is an error.
//
// Nodes outside every tetrahedron. Gmsh 4.8 writes every node of every
// saved element. With physical groups defined (and Mesh.SaveAll = 0) it
// saves only the elements of physical groups, so a mesh with a Physical
// Volume has no stray nodes. Without any physical group it saves everything,
// including a point element (type 15) and a node for every geometry point,
// even points that are no part of the volume mesh, such as the centre of a
// Circle arc or a free-standing Point (measured with gmsh 4.8.4:
// a built-in-kernel sphere gave 134 nodes, 2 of them in no tetrahedron).
// So a node that is referenced only by point/line/triangle elements that
// belong to no physical group is dropped, silently: it is geometry, not
// mesh. A node in a physical group but in no tetrahedron is an error (the
// group would refer to something the FEM model does not have), and so is a
// node that no element references at all (validate_mesh: unreferenced node).
//
// Counts in the file are only checked to be possible (no more entries than
// bytes left, LineScanner::count): none sizes an allocation, entries are
// appended as they are read, so memory follows the file's real content and
// a truncated file gets "end of file after 3 of the 5 nodes".

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/core/line_scanner.hpp"
#include "softgrasp/core/text.hpp"
#include "softgrasp/fem/mesh_checks.hpp"
#include "softgrasp/fem/mesh_io.hpp"

namespace softgrasp::fem {

namespace {

using core::LineScanner;

struct ElementType {
  int dim;
  int num_nodes;
};

std::optional<ElementType> supported_type(std::int64_t type) {
  switch (type) {
    case 15:
      return ElementType{0, 1};
    case 1:
      return ElementType{1, 2};
    case 2:
      return ElementType{2, 3};
    case 4:
      return ElementType{3, 4};
    default:
      return std::nullopt;
  }
}

[[noreturn]] void fail_unsupported_type(const LineScanner& s, std::int64_t type) {
  std::string what;
  switch (type) {
    case 3:
      what = "; type 3 is a 4-node quadrangle (mesh without recombination)";
      break;
    case 5:
      what = "; type 5 is an 8-node hexahedron (mesh with tetrahedra, without recombination)";
      break;
    case 6:
      what = "; type 6 is a 6-node prism (mesh with tetrahedra only)";
      break;
    case 7:
      what = "; type 7 is a 5-node pyramid (mesh with tetrahedra only)";
      break;
    case 8:
    case 9:
    case 11:
    case 16:
    case 10:
    case 12:
    case 17:
      what = fmt::format(
          "; type {} is a second-order element (mesh with first-order elements: -order 1, Mesh.ElementOrder "
          "= 1)",
          type);
      break;
    default:
      break;
  }
  s.fail(
      fmt::format("unsupported element type {} (only 4-node tetrahedra, type 4; points, lines and triangles, "
                  "types 15, 1 and 2, for physical groups){}",
                  type, what));
}

struct RawNode {
  Tag tag;
  Eigen::Vector3d x;
  std::int64_t line;
};

struct RawElement {
  Tag tag;
  std::array<Tag, 4> nodes;
  std::int64_t line;
  // MSH 2: the physical tag (0: none). MSH 4: the element block index.
  std::int64_t group_key;
  std::int8_t dim;
  std::int8_t num_nodes;
};

struct ElementBlock {
  int dim;
  std::int64_t entity;
  std::int64_t line;
};

struct GmshFile {
  int major = 0;  // 2 or 4
  std::map<std::pair<int, std::int64_t>, std::string> physical_names;
  bool has_entities = false;
  std::map<std::pair<int, std::int64_t>, std::vector<std::int64_t>> entity_physicals;
  std::vector<RawNode> nodes;
  std::vector<RawElement> elements;
  std::vector<ElementBlock> blocks;
};

// Advances to the next data line of a counted section.
void next_entry(LineScanner& s, std::string_view section, std::string_view what, std::int64_t expected,
                std::int64_t read) {
  if (!s.next()) {
    s.fail(fmt::format("end of file inside {} after {} of the {} {} announced (truncated file?)", section,
                       read, expected, what));
  }
  if (s.tokens()[0].front() == '$') {
    s.fail(fmt::format("{} ends ({}) after {} of the {} {} announced (wrong count or truncated section)",
                       section, core::quote_token(s.tokens()[0]), read, expected, what));
  }
}

void expect_end(LineScanner& s, std::string_view section, std::string_view after) {
  const std::string end = fmt::format("$End{}", section.substr(1));
  if (!s.next()) s.fail(fmt::format("end of file inside {}: missing {} (truncated file?)", section, end));
  if (s.size() != 1 || s.tokens()[0] != end) {
    s.fail(fmt::format("expected {} after {}, found {} (wrong count?)", end, after,
                       core::quote_token(s.line())));
  }
}

// The coordinates x, y, z of node `tag` from tokens first..first+2.
Eigen::Vector3d coordinates(const LineScanner& s, std::size_t first, Tag tag) {
  static constexpr std::array<char, 3> kAxis{'x', 'y', 'z'};
  Eigen::Vector3d x;
  for (std::size_t k = 0; k < 3; ++k) {
    const std::string_view token = s.tokens()[first + k];
    const auto value = core::parse_real(token);
    if (!value) {
      s.fail(fmt::format("node {}: expected the {} coordinate (a number), found {}", tag, kAxis[k],
                         core::quote_token(token)));
    }
    if (!std::isfinite(*value)) {
      s.fail(fmt::format("node {}: the {} coordinate is not finite ({})", tag, kAxis[k],
                         core::quote_token(token)));
    }
    x(static_cast<Eigen::Index>(k)) = *value;
  }
  return x;
}

void parse_format(LineScanner& s, GmshFile& file) {
  if (!s.next()) s.fail("end of file inside $MeshFormat (truncated file?)");
  s.expect_size(3, "version, file type, data size");
  const std::string_view version = s.tokens()[0];
  const std::int64_t file_type = s.integer(1, "file type (0 ASCII, 1 binary)");
  if (file_type == 1) {
    s.fail("binary MSH is not supported; re-export as ASCII with -format msh41 / Mesh.Binary=0");
  }
  if (file_type != 0) s.fail(fmt::format("file type must be 0 (ASCII) or 1 (binary), found {}", file_type));
  if (version == "2" || version == "2.0" || version == "2.1" || version == "2.2") {
    file.major = 2;
  } else if (version == "4.1") {
    file.major = 4;
  } else {
    s.fail(
        fmt::format("MSH version {} is not supported (only 2.2 and 4.1 ASCII); re-export with -format msh41",
                    core::quote_token(version)));
  }
  expect_end(s, "$MeshFormat", "the format line");
}

void parse_physical_names(LineScanner& s, GmshFile& file) {
  if (!s.next()) s.fail("end of file inside $PhysicalNames (truncated file?)");
  s.expect_size(1, "number of physical names");
  const std::int64_t n = s.count(0, "number of physical names");
  for (std::int64_t i = 0; i < n; ++i) {
    next_entry(s, "$PhysicalNames", "names", n, i);
    s.expect_at_least(3, "dimension, physical tag, \"name\"");
    const std::int64_t dim = s.integer(0, "dimension");
    const std::int64_t tag = s.integer(1, "physical tag");
    if (dim < 0 || dim > 3) s.fail(fmt::format("physical name dimension must be 0..3, found {}", dim));
    const std::string_view line = s.line();
    const std::size_t open = line.find('"');
    const std::size_t close = line.rfind('"');
    if (open == std::string_view::npos || close == open) {
      s.fail("expected a quoted physical name, e.g. 2 1 \"top\"");
    }
    const auto key = std::make_pair(static_cast<int>(dim), tag);
    if (file.physical_names.contains(key)) {
      s.fail(fmt::format("physical group {} of dimension {} is named twice", tag, dim));
    }
    file.physical_names[key] = std::string(line.substr(open + 1, close - open - 1));
  }
  expect_end(s, "$PhysicalNames", "the names");
}

void parse_entities(LineScanner& s, GmshFile& file) {
  if (file.has_entities) s.fail("second $Entities section");
  file.has_entities = true;
  if (!s.next()) s.fail("end of file inside $Entities (truncated file?)");
  s.expect_size(4, "numbers of points, curves, surfaces and volumes");
  std::array<std::int64_t, 4> counts{};
  for (std::size_t d = 0; d < 4; ++d) counts[d] = s.count(d, "number of entities");
  static constexpr std::array<const char*, 4> kNames{"point", "curve", "surface", "volume"};
  for (std::size_t d = 0; d < 4; ++d) {
    for (std::int64_t i = 0; i < counts[d]; ++i) {
      next_entry(s, "$Entities", "entities", counts[0] + counts[1] + counts[2] + counts[3], i);
      const std::size_t first_phys = d == 0 ? 5 : 8;
      s.expect_at_least(first_phys, fmt::format("a {} entity", kNames[d]));
      const std::int64_t tag = s.integer(0, fmt::format("{} tag", kNames[d]));
      for (std::size_t k = 1; k < first_phys - 1; ++k) static_cast<void>(s.real(k, "entity coordinate"));
      const std::int64_t num_phys = s.count_on_line(first_phys - 1, "number of physical tags");
      std::vector<std::int64_t> phys;
      s.expect_at_least(first_phys + static_cast<std::size_t>(num_phys), "physical tags");
      for (std::int64_t k = 0; k < num_phys; ++k) {
        phys.push_back(s.integer(first_phys + static_cast<std::size_t>(k), "physical tag"));
      }
      if (d == 0) {
        s.expect_size(first_phys + static_cast<std::size_t>(num_phys), "a point entity");
      } else {
        const std::size_t at = first_phys + static_cast<std::size_t>(num_phys);
        const std::int64_t num_bounding = s.count_on_line(at, "number of bounding entities");
        s.expect_size(at + 1 + static_cast<std::size_t>(num_bounding), fmt::format("a {} entity", kNames[d]));
        for (std::int64_t k = 0; k < num_bounding; ++k) {
          static_cast<void>(s.integer(at + 1 + static_cast<std::size_t>(k), "bounding entity tag"));
        }
      }
      const auto key = std::make_pair(static_cast<int>(d), tag);
      if (file.entity_physicals.contains(key)) s.fail(fmt::format("duplicate {} entity {}", kNames[d], tag));
      file.entity_physicals[key] = std::move(phys);
    }
  }
  expect_end(s, "$Entities", "the entities");
}

void parse_nodes(LineScanner& s, GmshFile& file) {
  if (!file.nodes.empty()) s.fail("second $Nodes section");
  if (!s.next()) s.fail("end of file inside $Nodes (truncated file?)");
  if (file.major == 2) {
    s.expect_size(1, "number of nodes");
    const std::int64_t n = s.count(0, "number of nodes");
    for (std::int64_t i = 0; i < n; ++i) {
      next_entry(s, "$Nodes", "nodes", n, i);
      s.expect_size(4, "node tag, x, y, z");
      const Tag tag = s.integer(0, "node tag");
      file.nodes.push_back({tag, coordinates(s, 1, tag), s.line_number()});
    }
    expect_end(s, "$Nodes", fmt::format("the {} nodes", n));
    return;
  }
  s.expect_size(4, "numEntityBlocks numNodes minNodeTag maxNodeTag");
  const std::int64_t num_blocks = s.count(0, "number of node blocks");
  const std::int64_t num_nodes = s.count(1, "number of nodes");
  static_cast<void>(s.integer(2, "minimum node tag"));
  static_cast<void>(s.integer(3, "maximum node tag"));
  std::int64_t read = 0;
  std::vector<Tag> tags;
  for (std::int64_t b = 0; b < num_blocks; ++b) {
    next_entry(s, "$Nodes", "node blocks", num_blocks, b);
    s.expect_size(4, "entityDim entityTag parametric numNodesInBlock");
    const std::int64_t dim = s.integer(0, "entity dimension");
    static_cast<void>(s.integer(1, "entity tag"));
    const std::int64_t parametric = s.integer(2, "parametric flag");
    const std::int64_t n = s.count(3, "number of nodes in the block");
    if (dim < 0 || dim > 3) s.fail(fmt::format("entity dimension must be 0..3, found {}", dim));
    if (parametric != 0 && parametric != 1)
      s.fail(fmt::format("parametric flag must be 0 or 1, found {}", parametric));
    if (read + n > num_nodes) {
      s.fail(fmt::format("node blocks hold more than the {} nodes the $Nodes header announces (wrong count)",
                         num_nodes));
    }
    tags.clear();
    for (std::int64_t i = 0; i < n; ++i) {
      next_entry(s, "$Nodes", "node tags of the block", n, i);
      s.expect_size(1, "a node tag");
      tags.push_back(s.integer(0, "node tag"));
    }
    const std::size_t values = 3 + static_cast<std::size_t>(parametric != 0 ? dim : 0);
    for (std::int64_t i = 0; i < n; ++i) {
      next_entry(s, "$Nodes", "node coordinates of the block", n, i);
      const Tag tag = tags[static_cast<std::size_t>(i)];
      s.expect_size(values, parametric != 0 ? "x, y, z and the parametric coordinates" : "x, y, z");
      for (std::size_t k = 3; k < values; ++k) static_cast<void>(s.real(k, "parametric coordinate"));
      file.nodes.push_back({tag, coordinates(s, 0, tag), s.line_number()});
    }
    read += n;
  }
  if (read != num_nodes) {
    s.fail(fmt::format("the node blocks hold {} nodes but the $Nodes header announces {} (wrong count)", read,
                       num_nodes));
  }
  expect_end(s, "$Nodes", fmt::format("the {} node blocks", num_blocks));
}

void read_element_nodes(const LineScanner& s, std::size_t first, int num_nodes, RawElement& e) {
  for (int k = 0; k < num_nodes; ++k) {
    e.nodes[static_cast<std::size_t>(k)] = s.integer(first + static_cast<std::size_t>(k), "node tag");
  }
}

void parse_elements(LineScanner& s, GmshFile& file, bool& seen) {
  if (seen) s.fail("second $Elements section");
  seen = true;
  if (!s.next()) s.fail("end of file inside $Elements (truncated file?)");
  if (file.major == 2) {
    s.expect_size(1, "number of elements");
    const std::int64_t n = s.count(0, "number of elements");
    for (std::int64_t i = 0; i < n; ++i) {
      next_entry(s, "$Elements", "elements", n, i);
      s.expect_at_least(3, "element tag, type, number of tags");
      RawElement e{};
      e.tag = s.integer(0, "element tag");
      const std::int64_t type_id = s.integer(1, "element type");
      const auto type = supported_type(type_id);
      if (!type) fail_unsupported_type(s, type_id);
      const std::int64_t num_tags = s.count_on_line(2, "number of element tags");
      s.expect_size(3 + static_cast<std::size_t>(num_tags) + static_cast<std::size_t>(type->num_nodes),
                    fmt::format("tag, type, {} tags and {} node tags", num_tags, type->num_nodes));
      e.group_key = num_tags > 0 ? s.integer(3, "physical tag") : 0;
      for (std::int64_t k = 1; k < num_tags; ++k)
        static_cast<void>(s.integer(3 + static_cast<std::size_t>(k), "tag"));
      read_element_nodes(s, 3 + static_cast<std::size_t>(num_tags), type->num_nodes, e);
      e.dim = static_cast<std::int8_t>(type->dim);
      e.num_nodes = static_cast<std::int8_t>(type->num_nodes);
      e.line = s.line_number();
      file.elements.push_back(e);
    }
    expect_end(s, "$Elements", fmt::format("the {} elements", n));
    return;
  }
  s.expect_size(4, "numEntityBlocks numElements minElementTag maxElementTag");
  const std::int64_t num_blocks = s.count(0, "number of element blocks");
  const std::int64_t num_elements = s.count(1, "number of elements");
  static_cast<void>(s.integer(2, "minimum element tag"));
  static_cast<void>(s.integer(3, "maximum element tag"));
  std::int64_t read = 0;
  for (std::int64_t b = 0; b < num_blocks; ++b) {
    next_entry(s, "$Elements", "element blocks", num_blocks, b);
    s.expect_size(4, "entityDim entityTag elementType numElementsInBlock");
    const std::int64_t dim = s.integer(0, "entity dimension");
    const std::int64_t entity = s.integer(1, "entity tag");
    const std::int64_t type_id = s.integer(2, "element type");
    const std::int64_t n = s.count(3, "number of elements in the block");
    const auto type = supported_type(type_id);
    if (!type) fail_unsupported_type(s, type_id);
    if (dim != type->dim) {
      s.fail(fmt::format("element type {} has dimension {} but the block's entity has dimension {}", type_id,
                         type->dim, dim));
    }
    if (read + n > num_elements) {
      s.fail(
          fmt::format("element blocks hold more than the {} elements the $Elements header announces (wrong "
                      "count)",
                      num_elements));
    }
    const auto block = static_cast<std::int64_t>(file.blocks.size());
    file.blocks.push_back({static_cast<int>(dim), entity, s.line_number()});
    for (std::int64_t i = 0; i < n; ++i) {
      next_entry(s, "$Elements", "elements of the block", n, i);
      s.expect_size(1 + static_cast<std::size_t>(type->num_nodes),
                    fmt::format("element tag and {} node tags", type->num_nodes));
      RawElement e{};
      e.tag = s.integer(0, "element tag");
      read_element_nodes(s, 1, type->num_nodes, e);
      e.group_key = block;
      e.dim = static_cast<std::int8_t>(type->dim);
      e.num_nodes = static_cast<std::int8_t>(type->num_nodes);
      e.line = s.line_number();
      file.elements.push_back(e);
    }
    read += n;
  }
  if (read != num_elements) {
    s.fail(
        fmt::format("the element blocks hold {} elements but the $Elements header announces {} (wrong count)",
                    read, num_elements));
  }
  expect_end(s, "$Elements", fmt::format("the {} element blocks", num_blocks));
}

void skip_section(LineScanner& s, std::string_view name) {
  const std::string end = fmt::format("$End{}", name.substr(1));
  const std::int64_t start = s.line_number();
  while (s.next()) {
    if (s.tokens()[0] == end) return;
  }
  s.fail(fmt::format("end of file inside the {} section begun on line {}: missing {} (truncated file?)",
                     core::quote_token(name), start, core::quote_token(end)));
}

GmshFile parse(LineScanner& s) {
  GmshFile file;
  bool seen_nodes = false;
  bool seen_elements = false;
  bool first = true;
  while (s.next()) {
    const std::string_view head = s.tokens()[0];
    if (first && head != "$MeshFormat") {
      s.fail(fmt::format("not a Gmsh MSH file: expected $MeshFormat on the first line, found {}",
                         core::quote_token(s.line())));
    }
    first = false;
    if (head.front() != '$' || s.size() != 1) {
      s.fail(fmt::format("expected a section header such as $Nodes, found {}", core::quote_token(s.line())));
    }
    if (head == "$MeshFormat") {
      if (file.major != 0) s.fail("second $MeshFormat section");
      parse_format(s, file);
    } else if (head == "$PhysicalNames") {
      parse_physical_names(s, file);
    } else if (head == "$Entities" && file.major == 4) {
      parse_entities(s, file);
    } else if (head == "$PartitionedEntities") {
      s.fail("partitioned MSH files are not supported; save the mesh without partitions");
    } else if (head == "$Nodes") {
      if (seen_nodes) s.fail("second $Nodes section");
      seen_nodes = true;
      parse_nodes(s, file);
    } else if (head == "$Elements") {
      parse_elements(s, file, seen_elements);
    } else if (head.starts_with("$End")) {
      s.fail(fmt::format("{} without a matching section start", core::quote_token(head)));
    } else {
      skip_section(s, head);
    }
  }
  if (first) s.fail_file("empty file: not a Gmsh MSH file");
  if (!seen_nodes) s.fail_file("no $Nodes section (truncated file?)");
  if (!seen_elements) s.fail_file("no $Elements section (truncated file?)");
  return file;
}

std::string group_name(const GmshFile& file, int dim, std::int64_t phys) {
  const auto it = file.physical_names.find({dim, phys});
  if (it != file.physical_names.end() && !it->second.empty()) return it->second;
  return fmt::format("{}", phys);
}

// The physical groups (tags, of the element's dimension) an element
// belongs to.
std::span<const std::int64_t> element_groups(const GmshFile& file, const std::string& path,
                                             const RawElement& e) {
  if (file.major == 2) {
    if (e.group_key != 0) return {&e.group_key, 1};
    return {};
  }
  if (!file.has_entities) return {};
  const ElementBlock& block = file.blocks[static_cast<std::size_t>(e.group_key)];
  const auto it = file.entity_physicals.find({block.dim, block.entity});
  if (it == file.entity_physicals.end()) {
    throw core::InputError(
        fmt::format("{}:{}: the element block refers to entity {} of dimension {}, which is not in "
                    "$Entities",
                    path, block.line, block.entity, block.dim));
  }
  return it->second;
}

TetMesh assemble(const GmshFile& file, const std::string& path) {
  // Node tags -> raw node index.
  std::vector<std::size_t> order(file.nodes.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&file](std::size_t a, std::size_t b) { return file.nodes[a].tag < file.nodes[b].tag; });
  for (std::size_t i = 1; i < order.size(); ++i) {
    const RawNode& a = file.nodes[order[i - 1]];
    const RawNode& b = file.nodes[order[i]];
    if (a.tag == b.tag) {
      throw core::InputError(
          fmt::format("{}:{}: node {}: duplicate node tag {}; node {} (line {}) has the same tag", path,
                      b.line, b.tag, b.tag, a.tag, a.line));
    }
  }
  const auto find_node = [&](Tag tag) -> std::optional<std::size_t> {
    const auto it = std::lower_bound(order.begin(), order.end(), tag,
                                     [&file](std::size_t i, Tag t) { return file.nodes[i].tag < t; });
    if (it == order.end() || file.nodes[*it].tag != tag) return std::nullopt;
    return *it;
  };

  // Unique element tags over all element types.
  {
    std::vector<std::pair<Tag, std::int64_t>> tags;
    tags.reserve(file.elements.size());
    for (const auto& e : file.elements) tags.emplace_back(e.tag, e.line);
    std::sort(tags.begin(), tags.end());
    for (std::size_t i = 1; i < tags.size(); ++i) {
      if (tags[i].first == tags[i - 1].first) {
        throw core::InputError(fmt::format(
            "{}:{}: element {}: duplicate element tag {}; element {} (line {}) has the "
            "same tag",
            path, tags[i].second, tags[i].first, tags[i].first, tags[i].first, tags[i - 1].second));
      }
    }
  }

  // Resolve node references; mark the nodes of tetrahedra and of any element.
  std::vector<std::array<std::size_t, 4>> resolved(file.elements.size());
  std::vector<char> in_tet(file.nodes.size(), 0);
  std::vector<char> in_element(file.nodes.size(), 0);
  std::size_t num_tets = 0;
  for (std::size_t i = 0; i < file.elements.size(); ++i) {
    const RawElement& e = file.elements[i];
    for (int k = 0; k < e.num_nodes; ++k) {
      const Tag tag = e.nodes[static_cast<std::size_t>(k)];
      const auto node = find_node(tag);
      if (!node) {
        throw core::InputError(fmt::format("{}:{}: element {} references node tag {}, which is not in $Nodes",
                                           path, e.line, e.tag, tag));
      }
      resolved[i][static_cast<std::size_t>(k)] = *node;
      in_element[*node] = 1;
      if (e.dim == 3) in_tet[*node] = 1;
    }
    if (e.dim == 3) ++num_tets;
  }
  if (num_tets == 0) {
    throw core::InputError(fmt::format(
        "{}: no 4-node tetrahedra (element type 4) in $Elements{}", path,
        file.elements.empty()
            ? std::string()
            : fmt::format(
                  " (only {} points, lines or triangles; with physical groups defined, gmsh saves only "
                  "their elements: add a Physical Volume)",
                  file.elements.size())));
  }

  // Physical groups must lie on the tetrahedral mesh.
  for (std::size_t i = 0; i < file.elements.size(); ++i) {
    const RawElement& e = file.elements[i];
    if (e.dim == 3) continue;
    const auto groups = element_groups(file, path, e);
    if (groups.empty()) continue;
    for (int k = 0; k < e.num_nodes; ++k) {
      const std::size_t node = resolved[i][static_cast<std::size_t>(k)];
      if (in_tet[node] == 0) {
        throw core::InputError(
            fmt::format("{}:{}: element {} of physical group {} uses node {} (line {}), which belongs to "
                        "no tetrahedron; "
                        "physical groups must lie on the tetrahedral mesh",
                        path, e.line, e.tag, core::quote_token(group_name(file, e.dim, groups.front())),
                        file.nodes[node].tag, file.nodes[node].line));
      }
    }
  }

  // Keep the nodes of tetrahedra, and nodes of no element at all (so that
  // validate_mesh reports them); drop geometry-only nodes (see the top).
  std::vector<Index> new_index(file.nodes.size(), -1);
  TetMesh mesh;
  MeshSourceMap where;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < file.nodes.size(); ++i) {
    if (in_tet[i] != 0 || in_element[i] == 0) new_index[i] = static_cast<Index>(kept++);
  }
  mesh.nodes.resize(3, static_cast<Eigen::Index>(kept));
  mesh.node_tags.reserve(kept);
  where.node_lines.reserve(kept);
  for (std::size_t i = 0; i < file.nodes.size(); ++i) {
    if (new_index[i] < 0) continue;
    mesh.nodes.col(new_index[i]) = file.nodes[i].x;
    mesh.node_tags.push_back(file.nodes[i].tag);
    where.node_lines.push_back(file.nodes[i].line);
  }
  mesh.tets.reserve(num_tets);
  mesh.tet_tags.reserve(num_tets);
  where.tet_lines.reserve(num_tets);
  for (std::size_t i = 0; i < file.elements.size(); ++i) {
    const RawElement& e = file.elements[i];
    if (e.dim != 3) continue;
    std::array<Index, 4> tet{};
    for (std::size_t k = 0; k < 4; ++k) tet[k] = new_index[resolved[i][k]];
    mesh.tets.push_back(tet);
    mesh.tet_tags.push_back(e.tag);
    where.tet_lines.push_back(e.line);
  }
  std::map<std::pair<int, std::int64_t>, std::vector<Index>*> group_members;
  for (std::size_t i = 0; i < file.elements.size(); ++i) {
    const RawElement& e = file.elements[i];
    for (std::int64_t phys : element_groups(file, path, e)) {
      auto [it, added] = group_members.try_emplace({e.dim, phys}, nullptr);
      if (added) it->second = &mesh.node_groups[group_name(file, e.dim, phys)];
      for (int k = 0; k < e.num_nodes; ++k) {
        it->second->push_back(new_index[resolved[i][static_cast<std::size_t>(k)]]);
      }
    }
  }
  mesh.source = path;
  validate_mesh(mesh, MeshValidationOptions{}, where);
  return mesh;
}

}  // namespace

TetMesh parse_gmsh(std::string_view text, const std::string& source) {
  LineScanner scanner(text, source);
  const GmshFile file = parse(scanner);
  return assemble(file, source);
}

TetMesh read_gmsh(const std::filesystem::path& path) {
  return parse_gmsh(core::read_file(path, "Gmsh mesh", kMaxMeshFileBytes), path.string());
}

}  // namespace softgrasp::fem
