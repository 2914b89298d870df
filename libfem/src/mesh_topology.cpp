#include "mesh_topology.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <tuple>

#include "softgrasp/core/error.hpp"

namespace softgrasp::fem::detail {

MeshLocator::MeshLocator(const TetMesh& mesh, const MeshSourceMap* where) : mesh_(mesh), where_(where) {
  const std::string fallback = mesh.source.empty() ? std::string("(in-memory mesh)") : mesh.source;
  tet_file_ = (where_ != nullptr && !where_->tet_file.empty()) ? where_->tet_file : fallback;
  node_file_ = (where_ != nullptr && !where_->node_file.empty()) ? where_->node_file : fallback;
}

std::int64_t MeshLocator::tet_line(Index tet) const {
  if (where_ == nullptr || tet < 0 || static_cast<std::size_t>(tet) >= where_->tet_lines.size()) return 0;
  return where_->tet_lines[static_cast<std::size_t>(tet)];
}

std::int64_t MeshLocator::node_line(Index node) const {
  if (where_ == nullptr || node < 0 || static_cast<std::size_t>(node) >= where_->node_lines.size()) return 0;
  return where_->node_lines[static_cast<std::size_t>(node)];
}

Tag MeshLocator::tet_tag(Index tet) const {
  if (tet >= 0 && static_cast<std::size_t>(tet) < mesh_.tet_tags.size() &&
      mesh_.tet_tags.size() == mesh_.tets.size()) {
    return mesh_.tet_tags[static_cast<std::size_t>(tet)];
  }
  return static_cast<Tag>(tet) + 1;
}

Tag MeshLocator::node_tag(Index node) const {
  if (node >= 0 && static_cast<std::size_t>(node) < mesh_.node_tags.size() &&
      mesh_.node_tags.size() == static_cast<std::size_t>(mesh_.nodes.cols())) {
    return mesh_.node_tags[static_cast<std::size_t>(node)];
  }
  return static_cast<Tag>(node) + 1;
}

std::string MeshLocator::tet_at(Index tet) const {
  const std::int64_t line = tet_line(tet);
  if (line > 0) return fmt::format("{}:{}: element {}", tet_file_, line, tet_tag(tet));
  return fmt::format("{}: element {}", tet_file_, tet_tag(tet));
}

std::string MeshLocator::tet_ref(Index tet) const {
  const std::int64_t line = tet_line(tet);
  if (line > 0) return fmt::format("element {} (line {})", tet_tag(tet), line);
  return fmt::format("element {}", tet_tag(tet));
}

std::string MeshLocator::node_at(Index node) const {
  const std::int64_t line = node_line(node);
  if (line > 0) return fmt::format("{}:{}: node {}", node_file_, line, node_tag(node));
  return fmt::format("{}: node {}", node_file_, node_tag(node));
}

std::string MeshLocator::node_ref(Index node) const {
  const std::int64_t line = node_line(node);
  if (line > 0) return fmt::format("node {} (line {})", node_tag(node), line);
  return fmt::format("node {}", node_tag(node));
}

std::string MeshLocator::node_name(Index node) const { return fmt::format("node {}", node_tag(node)); }

namespace {

// Outward faces of a positively oriented tetrahedron (a, b, c, d):
// (b − a) × (c − a) points away from the fourth node.
constexpr std::array<std::array<int, 3>, 4> kOutwardFaces{{{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}}};

struct FaceRecord {
  std::array<Index, 3> key;  // sorted node indices
  Index tet;
  std::int8_t local;   // face number in kOutwardFaces
  std::int8_t parity;  // 0: the oriented face is an even permutation of key
};

struct EdgeRecord {
  Index lo;
  Index hi;
  Index triangle;
  bool forward;  // the triangle traverses lo -> hi
};

std::int8_t permutation_parity(Index a, Index b, Index c) {
  return static_cast<std::int8_t>(((a > b) + (a > c) + (b > c)) % 2);
}

}  // namespace

BoundaryTriangles boundary_triangles(const TetMesh& mesh, const MeshLocator& locate) {
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    for (Index v : mesh.tets[t]) {
      if (v < 0 || v >= mesh.nodes.cols()) {
        throw core::InputError(fmt::format("{} references node index {}, outside 0..{}",
                                           locate.tet_at(static_cast<Index>(t)), v, mesh.nodes.cols() - 1));
      }
    }
  }
  std::vector<FaceRecord> faces;
  faces.reserve(mesh.tets.size() * 4);
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    const auto& tet = mesh.tets[t];
    for (std::size_t f = 0; f < kOutwardFaces.size(); ++f) {
      const Index a = tet[static_cast<std::size_t>(kOutwardFaces[f][0])];
      const Index b = tet[static_cast<std::size_t>(kOutwardFaces[f][1])];
      const Index c = tet[static_cast<std::size_t>(kOutwardFaces[f][2])];
      std::array<Index, 3> key{a, b, c};
      std::sort(key.begin(), key.end());
      faces.push_back({key, static_cast<Index>(t), static_cast<std::int8_t>(f), permutation_parity(a, b, c)});
    }
  }
  std::sort(faces.begin(), faces.end(), [](const FaceRecord& l, const FaceRecord& r) {
    return std::tie(l.key, l.tet, l.local) < std::tie(r.key, r.tet, r.local);
  });

  BoundaryTriangles out;
  for (std::size_t i = 0; i < faces.size();) {
    std::size_t j = i + 1;
    while (j < faces.size() && faces[j].key == faces[i].key) ++j;
    const auto& key = faces[i].key;
    if (j - i == 1) {
      const auto& tet = mesh.tets[static_cast<std::size_t>(faces[i].tet)];
      const auto& lf = kOutwardFaces[static_cast<std::size_t>(faces[i].local)];
      out.triangles.push_back({tet[static_cast<std::size_t>(lf[0])], tet[static_cast<std::size_t>(lf[1])],
                               tet[static_cast<std::size_t>(lf[2])]});
      out.owners.push_back(faces[i].tet);
    } else if (j - i == 2) {
      if (faces[i].parity == faces[i + 1].parity) {
        throw core::InputError(fmt::format(
            "{} and {} lie on the same side of their common face ({}, {}, {}): the tetrahedra overlap",
            locate.tet_at(faces[i].tet), locate.tet_ref(faces[i + 1].tet), locate.node_name(key[0]),
            locate.node_name(key[1]), locate.node_name(key[2])));
      }
    } else {
      std::string others;
      for (std::size_t k = i + 1; k < j && k < i + 6; ++k) {
        others += (k == i + 1 ? "" : ", ") + locate.tet_ref(faces[k].tet);
      }
      if (j - i > 6) others += ", ...";
      throw core::InputError(fmt::format(
          "{}: non-manifold mesh: the face ({}, {}, {}) is shared by {} tetrahedra ({} and {}); a face can "
          "belong to at most 2",
          locate.tet_at(faces[i].tet), locate.node_name(key[0]), locate.node_name(key[1]),
          locate.node_name(key[2]), j - i, locate.tet_ref(faces[i].tet), others));
    }
    i = j;
  }
  faces.clear();
  faces.shrink_to_fit();

  // Boundary edges: each in exactly two boundary triangles, traversed once in
  // each direction.
  std::vector<EdgeRecord> edges;
  edges.reserve(out.triangles.size() * 3);
  for (std::size_t t = 0; t < out.triangles.size(); ++t) {
    const auto& tri = out.triangles[t];
    for (std::size_t e = 0; e < 3; ++e) {
      const Index a = tri[e];
      const Index b = tri[(e + 1) % 3];
      edges.push_back({std::min(a, b), std::max(a, b), static_cast<Index>(t), a < b});
    }
  }
  std::sort(edges.begin(), edges.end(), [](const EdgeRecord& l, const EdgeRecord& r) {
    return std::tie(l.lo, l.hi, l.triangle) < std::tie(r.lo, r.hi, r.triangle);
  });
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi) ++j;
    const std::size_t n = j - i;
    const Index owner = out.owners[static_cast<std::size_t>(edges[i].triangle)];
    if (n != 2) {
      throw core::InputError(fmt::format(
          "{}: non-manifold surface: the boundary edge between {} and {} is shared by {} boundary triangle{} "
          "(first in {}); every boundary edge must be shared by exactly 2 (do two parts of the mesh touch "
          "along an edge?)",
          locate.tet_file(), locate.node_name(edges[i].lo), locate.node_name(edges[i].hi), n,
          n == 1 ? "" : "s", locate.tet_ref(owner)));
    }
    if (edges[i].forward == edges[i + 1].forward) {
      throw core::InputError(
          fmt::format("{}: inconsistently oriented surface: the boundary edge between {} and {} runs the "
                      "same way in both "
                      "of its triangles (of {} and {})",
                      locate.tet_file(), locate.node_name(edges[i].lo), locate.node_name(edges[i].hi),
                      locate.tet_ref(owner),
                      locate.tet_ref(out.owners[static_cast<std::size_t>(edges[i + 1].triangle)])));
    }
    i = j;
  }
  edges.clear();
  edges.shrink_to_fit();

  // Boundary nodes: the triangles around each must form a single fan, else
  // two parts of the body touch at one node.
  const auto num_nodes = static_cast<std::size_t>(mesh.nodes.cols());
  std::vector<std::size_t> start(num_nodes + 1, 0);
  for (const auto& tri : out.triangles) {
    for (Index v : tri) ++start[static_cast<std::size_t>(v) + 1];
  }
  for (std::size_t v = 0; v < num_nodes; ++v) start[v + 1] += start[v];
  std::vector<Index> incident(start[num_nodes]);
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t t = 0; t < out.triangles.size(); ++t) {
      for (Index v : out.triangles[t]) incident[fill[static_cast<std::size_t>(v)]++] = static_cast<Index>(t);
    }
  }
  std::vector<std::pair<Index, Index>> link;  // (b, c) for triangle (v, b, c)
  for (std::size_t v = 0; v < num_nodes; ++v) {
    const std::size_t k = start[v + 1] - start[v];
    if (k == 0) continue;
    link.clear();
    for (std::size_t s = start[v]; s < start[v + 1]; ++s) {
      const auto& tri = out.triangles[static_cast<std::size_t>(incident[s])];
      const std::size_t at = tri[0] == static_cast<Index>(v) ? 0 : (tri[1] == static_cast<Index>(v) ? 1 : 2);
      link.emplace_back(tri[(at + 1) % 3], tri[(at + 2) % 3]);
    }
    std::sort(link.begin(), link.end());
    std::size_t steps = 0;
    Index cur = link.front().second;
    const Index first = link.front().first;
    while (steps < k) {
      ++steps;
      if (cur == first) break;
      const auto it = std::lower_bound(link.begin(), link.end(), std::pair<Index, Index>(cur, -1));
      if (it == link.end() || it->first != cur) break;
      cur = it->second;
    }
    if (steps != k || cur != first) {
      throw core::InputError(
          fmt::format("{}: non-manifold surface at boundary {}: its {} boundary triangles form more than one "
                      "fan (two parts "
                      "of the mesh touch at this node; first in {})",
                      locate.node_file(), locate.node_ref(static_cast<Index>(v)), k,
                      locate.tet_ref(out.owners[static_cast<std::size_t>(incident[start[v]])])));
    }
  }
  return out;
}

}  // namespace softgrasp::fem::detail
