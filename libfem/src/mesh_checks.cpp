#include "softgrasp/fem/mesh_checks.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numeric>
#include <tuple>
#include <utility>

#include "mesh_topology.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/core/text.hpp"

namespace softgrasp::fem {

namespace {

using detail::MeshLocator;

constexpr std::size_t kMaxListed = 5;

// ", element 80 (line 1237), element 91 (line 1248) and 7 more" for the
// offenders after the first.
template <typename Name>
std::string list_more(const std::vector<Index>& items, Name name) {
  if (items.size() <= 1) return {};
  std::string out = fmt::format("; {} more: ", items.size() - 1);
  const std::size_t shown = std::min(items.size(), kMaxListed + 1);
  for (std::size_t i = 1; i < shown; ++i) out += (i == 1 ? "" : ", ") + name(items[i]);
  if (items.size() > shown) out += ", ...";
  return out;
}

void fill_default_tags(TetMesh& mesh, const MeshLocator& locate) {
  const auto num_nodes = static_cast<std::size_t>(mesh.nodes.cols());
  if (mesh.node_tags.empty() && num_nodes > 0) {
    mesh.node_tags.resize(num_nodes);
    std::iota(mesh.node_tags.begin(), mesh.node_tags.end(), Tag{1});
  }
  if (mesh.tet_tags.empty() && !mesh.tets.empty()) {
    mesh.tet_tags.resize(mesh.tets.size());
    std::iota(mesh.tet_tags.begin(), mesh.tet_tags.end(), Tag{1});
  }
  if (mesh.node_tags.size() != num_nodes) {
    throw core::InputError(fmt::format("{}: the mesh has {} nodes but {} node tags", locate.node_file(),
                                       num_nodes, mesh.node_tags.size()));
  }
  if (mesh.tet_tags.size() != mesh.tets.size()) {
    throw core::InputError(fmt::format("{}: the mesh has {} tetrahedra but {} element tags",
                                       locate.tet_file(), mesh.tets.size(), mesh.tet_tags.size()));
  }
}

template <typename At, typename Ref>
void check_unique_tags(const std::vector<Tag>& tags, At at, Ref ref, std::string_view what) {
  std::vector<Index> order(tags.size());
  std::iota(order.begin(), order.end(), Index{0});
  std::stable_sort(order.begin(), order.end(), [&tags](Index a, Index b) {
    return tags[static_cast<std::size_t>(a)] < tags[static_cast<std::size_t>(b)];
  });
  for (std::size_t i = 1; i < order.size(); ++i) {
    const auto a = static_cast<std::size_t>(order[i - 1]);
    const auto b = static_cast<std::size_t>(order[i]);
    if (tags[a] == tags[b]) {
      throw core::InputError(fmt::format("{}: duplicate {} tag {}; {} has the same tag", at(order[i]), what,
                                         tags[b], ref(order[i - 1])));
    }
  }
}

void check_coordinates(const TetMesh& mesh, const MeshLocator& locate) {
  for (Index i = 0; i < mesh.num_nodes(); ++i) {
    if (!mesh.nodes.col(i).allFinite()) {
      throw core::InputError(fmt::format("{} has a non-finite coordinate ({}, {}, {})", locate.node_at(i),
                                         mesh.nodes(0, i), mesh.nodes(1, i), mesh.nodes(2, i)));
    }
  }
}

void check_connectivity(const TetMesh& mesh, const MeshLocator& locate) {
  const Index n = mesh.num_nodes();
  for (Index t = 0; t < mesh.num_tets(); ++t) {
    const auto& tet = mesh.tets[static_cast<std::size_t>(t)];
    for (std::size_t k = 0; k < 4; ++k) {
      if (tet[k] < 0 || tet[k] >= n) {
        throw core::InputError(
            fmt::format("{} references node index {}, outside 0..{}", locate.tet_at(t), tet[k], n - 1));
      }
      for (std::size_t l = 0; l < k; ++l) {
        if (tet[k] == tet[l]) {
          throw core::InputError(fmt::format("{} is degenerate: it references {} twice", locate.tet_at(t),
                                             locate.node_ref(tet[k])));
        }
      }
    }
  }
  std::vector<char> used(static_cast<std::size_t>(n), 0);
  for (const auto& tet : mesh.tets) {
    for (Index v : tet) used[static_cast<std::size_t>(v)] = 1;
  }
  std::vector<Index> unused;
  for (Index i = 0; i < n; ++i) {
    if (used[static_cast<std::size_t>(i)] == 0) unused.push_back(i);
  }
  if (!unused.empty()) {
    throw core::InputError(fmt::format("{} is not referenced by any tetrahedron (unreferenced node){}",
                                       locate.node_at(unused.front()),
                                       list_more(unused, [&locate](Index i) { return locate.node_ref(i); })));
  }
  // Two tetrahedra on the same four nodes.
  std::vector<std::pair<std::array<Index, 4>, Index>> sorted;
  sorted.reserve(mesh.tets.size());
  for (Index t = 0; t < mesh.num_tets(); ++t) {
    auto key = mesh.tets[static_cast<std::size_t>(t)];
    std::sort(key.begin(), key.end());
    sorted.emplace_back(key, t);
  }
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 1; i < sorted.size(); ++i) {
    if (sorted[i].first == sorted[i - 1].first) {
      throw core::InputError(fmt::format("{} has the same four nodes as {} (duplicate tetrahedron)",
                                         locate.tet_at(sorted[i].second),
                                         locate.tet_ref(sorted[i - 1].second)));
    }
  }
}

void check_and_orient(TetMesh& mesh, const MeshValidationOptions& options, const MeshLocator& locate) {
  const Eigen::Vector3d lo = mesh.nodes.rowwise().minCoeff();
  const Eigen::Vector3d hi = mesh.nodes.rowwise().maxCoeff();
  const double diagonal = (hi - lo).norm();
  const double tolerance = options.degenerate_volume_tolerance * diagonal * diagonal * diagonal;

  std::vector<Index> degenerate;
  std::vector<Index> positive;
  std::vector<Index> negative;
  std::vector<double> volume(mesh.tets.size());
  for (Index t = 0; t < mesh.num_tets(); ++t) {
    const double v = tet_signed_volume(mesh, t);
    volume[static_cast<std::size_t>(t)] = v;
    if (!(std::abs(v) >= tolerance) || v == 0.0) {
      degenerate.push_back(t);
    } else if (v > 0) {
      positive.push_back(t);
    } else {
      negative.push_back(t);
    }
  }
  if (!degenerate.empty()) {
    const Index t = degenerate.front();
    throw core::InputError(fmt::format(
        "{} is degenerate (flat): volume {:.3g} m^3, below the tolerance {:.3g} m^3 ({:g} x bounding-box "
        "diagonal^3){}",
        locate.tet_at(t), volume[static_cast<std::size_t>(t)], tolerance, options.degenerate_volume_tolerance,
        list_more(degenerate, [&locate](Index i) { return locate.tet_ref(i); })));
  }
  const bool all_negative = positive.empty();
  if (all_negative && options.accept_uniform_negative_orientation) {
    // The source's convention is the opposite orientation: swap two nodes.
    for (auto& tet : mesh.tets) std::swap(tet[1], tet[2]);
    return;
  }
  if (all_negative) {
    throw core::InputError(
        fmt::format("{} is negatively oriented (signed volume {:.3g} m^3), as are all {} tetrahedra; this "
                    "source requires "
                    "det[x1-x0, x2-x0, x3-x0] > 0",
                    locate.tet_at(0), volume[0], mesh.tets.size()));
  }
  if (!negative.empty()) {
    // Mixed signs: the minority is inverted (when only positive is accepted:
    // the negative ones).
    const bool name_positive =
        options.accept_uniform_negative_orientation && positive.size() < negative.size();
    const auto& inverted = name_positive ? positive : negative;
    const Index t = inverted.front();
    throw core::InputError(fmt::format(
        "{} is inverted: signed volume {:.3g} m^3 while {} of the {} tetrahedra have the opposite sign "
        "(det[x1-x0, x2-x0, x3-x0] must have one sign throughout){}",
        locate.tet_at(t), volume[static_cast<std::size_t>(t)], mesh.tets.size() - inverted.size(),
        mesh.tets.size(), list_more(inverted, [&locate](Index i) { return locate.tet_ref(i); })));
  }
}

// Distinct nodes at one position: the two sides of a crack (elements on
// either side referencing their own copy of the nodes on it). Each side
// passes every other check, but the body is cut in two there. Positions are
// compared on a grid of kCoincident × the bounding-box diagonal (after the
// orientation check, so the diagonal is > 0): O(n log n).
constexpr double kCoincident = 1e-9;

void check_coincident_nodes(const TetMesh& mesh, const MeshLocator& locate) {
  const Index n = mesh.num_nodes();
  const Eigen::Vector3d lo = mesh.nodes.rowwise().minCoeff();
  const double cell = kCoincident * (mesh.nodes.rowwise().maxCoeff() - lo).norm();
  using Key = std::array<std::int64_t, 3>;
  std::vector<std::pair<Key, Index>> keyed(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) {
    const Eigen::Vector3d q = ((mesh.nodes.col(i) - lo) / cell).array().round();
    keyed[static_cast<std::size_t>(i)] = {{static_cast<std::int64_t>(q.x()), static_cast<std::int64_t>(q.y()),
                                           static_cast<std::int64_t>(q.z())},
                                          i};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<Index> copies;  // every node at the position of an earlier one
  Index first_original = -1;
  for (std::size_t k = 1; k < keyed.size(); ++k) {
    if (keyed[k].first != keyed[k - 1].first) continue;
    if (copies.empty()) {
      std::size_t o = k - 1;
      while (o > 0 && keyed[o - 1].first == keyed[k].first) --o;
      first_original = keyed[o].second;
    }
    copies.push_back(keyed[k].second);
  }
  if (copies.empty()) return;
  const Index a = first_original;
  const Index b = copies.front();
  throw core::InputError(fmt::format(
      "{} is at the same position as {} ({:g}, {:g}, {:g}): coincident nodes, as on the two sides of a crack "
      "(elements on either side use their own copy of the nodes); merge them (gmsh: Coherence Mesh){}",
      locate.node_at(b), locate.node_ref(a), mesh.nodes(0, a), mesh.nodes(1, a), mesh.nodes(2, a),
      list_more(copies, [&locate](Index i) { return locate.node_ref(i); })));
}

void check_groups(TetMesh& mesh, const MeshLocator& locate) {
  for (auto& [name, members] : mesh.node_groups) {
    std::sort(members.begin(), members.end());
    members.erase(std::unique(members.begin(), members.end()), members.end());
    if (!members.empty() && (members.front() < 0 || members.back() >= mesh.num_nodes())) {
      throw core::InputError(fmt::format(
          "{}: node group {} holds node index {}, outside 0..{}", locate.node_file(), core::quote_token(name),
          members.front() < 0 ? members.front() : members.back(), mesh.num_nodes() - 1));
    }
  }
}

}  // namespace

void validate_mesh(TetMesh& mesh, const MeshValidationOptions& options, const MeshSourceMap& where) {
  const MeshLocator locate(mesh, &where);
  fill_default_tags(mesh, locate);
  if (mesh.tets.empty()) {
    throw core::InputError(fmt::format("{}: the mesh contains no tetrahedra", locate.tet_file()));
  }
  check_coordinates(mesh, locate);
  check_unique_tags(
      mesh.node_tags, [&locate](Index i) { return locate.node_at(i); },
      [&locate](Index i) { return locate.node_ref(i); }, "node");
  check_unique_tags(
      mesh.tet_tags, [&locate](Index i) { return locate.tet_at(i); },
      [&locate](Index i) { return locate.tet_ref(i); }, "element");
  check_connectivity(mesh, locate);
  check_and_orient(mesh, options, locate);
  check_coincident_nodes(mesh, locate);
  static_cast<void>(detail::boundary_triangles(mesh, locate));
  check_groups(mesh, locate);
  build_node_lookup(mesh);
}

void validate_mesh(TetMesh& mesh, const MeshValidationOptions& options) {
  validate_mesh(mesh, options, MeshSourceMap{});
}

}  // namespace softgrasp::fem
