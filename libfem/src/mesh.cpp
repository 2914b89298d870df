#include "softgrasp/fem/mesh.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cstddef>
#include <numeric>

namespace softgrasp::fem {

std::optional<Index> TetMesh::node_index(Tag tag) const {
  const auto n = static_cast<std::size_t>(nodes.cols());
  if (node_tags.size() != n) return std::nullopt;
  if (nodes_by_tag.size() == n) {
    const auto it = std::lower_bound(nodes_by_tag.begin(), nodes_by_tag.end(), tag, [this](Index i, Tag t) {
      return node_tags[static_cast<std::size_t>(i)] < t;
    });
    if (it != nodes_by_tag.end() && *it >= 0 && static_cast<std::size_t>(*it) < n &&
        node_tags[static_cast<std::size_t>(*it)] == tag) {
      return *it;
    }
    return std::nullopt;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (node_tags[i] == tag) return static_cast<Index>(i);
  }
  return std::nullopt;
}

std::optional<Index> TetMesh::tet_index(Tag tag) const {
  for (std::size_t i = 0; i < tet_tags.size(); ++i) {
    if (tet_tags[i] == tag) return static_cast<Index>(i);
  }
  return std::nullopt;
}

void build_node_lookup(TetMesh& mesh) {
  mesh.nodes_by_tag.resize(mesh.node_tags.size());
  std::iota(mesh.nodes_by_tag.begin(), mesh.nodes_by_tag.end(), Index{0});
  std::stable_sort(mesh.nodes_by_tag.begin(), mesh.nodes_by_tag.end(), [&mesh](Index a, Index b) {
    return mesh.node_tags[static_cast<std::size_t>(a)] < mesh.node_tags[static_cast<std::size_t>(b)];
  });
}

double tet_signed_volume(const Eigen::Vector3d& x0, const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                         const Eigen::Vector3d& x3) {
  return (x1 - x0).dot((x2 - x0).cross(x3 - x0)) / 6.0;
}

double tet_signed_volume(const TetMesh& mesh, Index tet) {
  const auto& t = mesh.tets[static_cast<std::size_t>(tet)];
  return tet_signed_volume(mesh.nodes.col(t[0]), mesh.nodes.col(t[1]), mesh.nodes.col(t[2]),
                           mesh.nodes.col(t[3]));
}

}  // namespace softgrasp::fem
