#include "softgrasp/fem/fem_model.hpp"

#include <cholmod.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

#include "softgrasp/core/error.hpp"

namespace softgrasp::fem {
namespace {

// A cholmod_common for setup-time calls, finished on scope exit.
class SetupCommon {
 public:
  SetupCommon() {
    cholmod_start(&c_);
    c_.print = 0;
    c_.error_handler = nullptr;
  }
  ~SetupCommon() { cholmod_finish(&c_); }
  SetupCommon(const SetupCommon&) = delete;
  SetupCommon& operator=(const SetupCommon&) = delete;
  cholmod_common* get() { return &c_; }

 private:
  cholmod_common c_{};
};

// Symmetric pattern (upper triangle incl. diagonal, stype = 1) of a graph
// given as sorted adjacency lists (neighbours exclude the vertex itself),
// with each vertex expanded to `block` × `block` entries.
struct Pattern {
  std::vector<int> p;
  std::vector<int> i;
  std::vector<double> x;
  cholmod_sparse view{};
};

void build_upper_pattern(const std::vector<std::vector<int>>& adj, int block, Pattern& out) {
  const int n = static_cast<int>(adj.size());
  out.p.assign(static_cast<std::size_t>(n) * block + 1, 0);
  out.i.clear();
  for (int j = 0; j < n; ++j) {
    for (int d = 0; d < block; ++d) {
      for (int nb : adj[static_cast<std::size_t>(j)]) {
        if (nb >= j) break;
        for (int e = 0; e < block; ++e) out.i.push_back(block * nb + e);
      }
      for (int e = 0; e <= d; ++e) out.i.push_back(block * j + e);
      out.p[static_cast<std::size_t>(block * j + d + 1)] = static_cast<int>(out.i.size());
    }
  }
  out.x.assign(out.i.size(), 1.0);
  cholmod_sparse& A = out.view;
  A.nrow = A.ncol = static_cast<std::size_t>(n) * block;
  A.nzmax = out.i.size();
  A.p = out.p.data();
  A.i = out.i.data();
  A.nz = nullptr;
  A.x = out.x.data();
  A.z = nullptr;
  A.stype = 1;
  A.itype = CHOLMOD_INT;
  A.xtype = CHOLMOD_PATTERN;
  A.dtype = CHOLMOD_DOUBLE;
  A.sorted = 1;
  A.packed = 1;
}

struct OrderingResult {
  Ordering ordering = Ordering::kAmd;
  std::vector<int> node_order;  // position -> natural free index
  double flops = std::numeric_limits<double>::infinity();
  double nnz_l = 0.0;
};

// Orders the node graph, expands to DOFs and runs CHOLMOD's symbolic
// analysis with that permutation plus its elimination-tree postorder. The
// postorder keeps each node's three DOFs together (they form a chain in the
// elimination tree); if it ever did not, the unpostordered permutation is used.
OrderingResult analyse_ordering(Ordering which, const std::vector<std::vector<int>>& adj,
                                const std::string& source) {
  const int n = static_cast<int>(adj.size());
  SetupCommon common;
  cholmod_common* c = common.get();
  Pattern node_graph;
  build_upper_pattern(adj, 1, node_graph);
  std::vector<int> perm(static_cast<std::size_t>(n));
  int ok = 0;
  if (which == Ordering::kMetis) {
    ok = cholmod_metis(&node_graph.view, nullptr, 0, 1, perm.data(), c);
  } else if (which == Ordering::kNestedDissection) {
    std::vector<int> cparent(static_cast<std::size_t>(n));
    std::vector<int> cmember(static_cast<std::size_t>(n));
    ok = cholmod_nested_dissection(&node_graph.view, nullptr, 0, perm.data(), cparent.data(), cmember.data(),
                                   c) >= 0;
  } else {
    ok = cholmod_amd(&node_graph.view, nullptr, 0, perm.data(), c);
  }
  if (!ok || c->status < CHOLMOD_OK) {
    throw core::InputError(fmt::format("{}: CHOLMOD {} ordering failed (status {})", source,
                                       which == Ordering::kMetis ? "METIS"
                                       : which == Ordering::kAmd ? "AMD"
                                                                 : "NESDIS",
                                       c->status));
  }

  Pattern dof_graph;
  build_upper_pattern(adj, 3, dof_graph);
  std::vector<int> dof_perm(static_cast<std::size_t>(3 * n));
  for (int k = 0; k < n; ++k) {
    for (int d = 0; d < 3; ++d)
      dof_perm[static_cast<std::size_t>(3 * k + d)] = 3 * perm[static_cast<std::size_t>(k)] + d;
  }
  OrderingResult result;
  result.ordering = which;
  for (int postorder = 1; postorder >= 0; --postorder) {
    c->nmethods = 1;
    c->method[0].ordering = CHOLMOD_GIVEN;
    c->postorder = postorder;
    c->supernodal = CHOLMOD_SUPERNODAL;
    cholmod_factor* L = cholmod_analyze_p(&dof_graph.view, dof_perm.data(), nullptr, 0, c);
    if (L == nullptr) {
      throw core::InputError(
          fmt::format("{}: CHOLMOD symbolic analysis failed (status {})", source, c->status));
    }
    const int* P = static_cast<const int*>(L->Perm);
    bool blocked = true;
    std::vector<int> order(static_cast<std::size_t>(n));
    for (int k = 0; k < n && blocked; ++k) {
      const int first = P[3 * k];
      blocked = first % 3 == 0 && P[3 * k + 1] == first + 1 && P[3 * k + 2] == first + 2;
      order[static_cast<std::size_t>(k)] = first / 3;
    }
    result.flops = c->fl;
    result.nnz_l = c->lnz;
    cholmod_free_factor(&L, c);
    if (blocked) {
      result.node_order = std::move(order);
      return result;
    }
  }
  result.node_order = perm;
  return result;
}

}  // namespace

Model::Model(TetMesh mesh, const MaterialParams& material, std::span<const Index> constrained_nodes,
             const ModelOptions& options)
    : mesh_(std::move(mesh)), material_(material) {
  validate_material(material_);
  lame_ = lame_parameters(material_);
  neo_hookean_ = neo_hookean_constants(material_);
  const Index n = mesh_.num_nodes();
  const std::string& source = mesh_.source.empty() ? std::string("mesh") : mesh_.source;
  if (n == 0 || mesh_.num_tets() == 0)
    throw core::InputError(fmt::format("{}: the mesh has no tetrahedra", source));

  std::vector<char> constrained(static_cast<std::size_t>(n), 0);
  for (Index c : constrained_nodes) {
    if (c < 0 || c >= n) {
      throw core::InputError(
          fmt::format("{}: constrained node index {} is out of range (the mesh has {} nodes)", source, c, n));
    }
    constrained[static_cast<std::size_t>(c)] = 1;
  }
  for (Index i = 0; i < n; ++i) {
    if (constrained[static_cast<std::size_t>(i)] != 0) constrained_nodes_.push_back(i);
  }
  // A static problem needs the rigid-body motions removed: at least three
  // constrained nodes that are not on one line.
  {
    bool spans_plane = false;
    if (constrained_nodes_.size() >= 3) {
      const Eigen::Vector3d p0 = mesh_.nodes.col(constrained_nodes_[0]);
      Eigen::Vector3d dir = Eigen::Vector3d::Zero();
      double extent = 0.0;
      for (Index c : constrained_nodes_) extent = std::max(extent, (mesh_.nodes.col(c) - p0).norm());
      for (Index c : constrained_nodes_) {
        const Eigen::Vector3d v = mesh_.nodes.col(c) - p0;
        if (dir.isZero() && v.norm() > 1e-9 * extent) {
          dir = v.normalized();
        } else if (!dir.isZero() && v.cross(dir).norm() > 1e-6 * extent) {
          spans_plane = true;
          break;
        }
      }
    }
    if (!spans_plane) {
      throw core::InputError(
          fmt::format("{}: the {} constrained node(s) do not remove rigid-body motion (need at least 3 nodes "
                      "not on one line)",
                      source, constrained_nodes_.size()));
    }
  }

  // Rest data.
  rest_.resize(mesh_.tets.size());
  double edge_sum = 0.0;
  for (std::size_t t = 0; t < mesh_.tets.size(); ++t) {
    Matrix34d X;
    for (int a = 0; a < 4; ++a) {
      const Index v = mesh_.tets[t][static_cast<std::size_t>(a)];
      if (v < 0 || v >= n) {
        throw core::InputError(
            fmt::format("{}: tetrahedron {} refers to node index {} out of range", source, t, v));
      }
      X.col(a) = mesh_.nodes.col(v);
    }
    rest_[t] = compute_rest_data(X);
    if (!(rest_[t].volume > 0.0) || !rest_[t].grad.allFinite()) {
      const Tag tag = t < mesh_.tet_tags.size() ? mesh_.tet_tags[t] : static_cast<Tag>(t + 1);
      throw core::InputError(fmt::format("{}: tetrahedron {} has non-positive rest volume {:.3e} m^3", source,
                                         tag, rest_[t].volume));
    }
    for (int a = 0; a < 4; ++a) {
      for (int b = a + 1; b < 4; ++b) edge_sum += (X.col(a) - X.col(b)).norm();
    }
  }
  edge_length_ = edge_sum / (6.0 * static_cast<double>(mesh_.tets.size()));

  // Natural numbering of the free nodes and their graph.
  std::vector<int> natural(static_cast<std::size_t>(n), -1);
  std::vector<Index> free_natural;
  for (Index i = 0; i < n; ++i) {
    if (constrained[static_cast<std::size_t>(i)] == 0) {
      natural[static_cast<std::size_t>(i)] = static_cast<int>(free_natural.size());
      free_natural.push_back(i);
    }
  }
  if (free_natural.empty())
    throw core::InputError(fmt::format("{}: every node is constrained; nothing to solve", source));
  const int nf = static_cast<int>(free_natural.size());
  std::vector<std::vector<int>> adj(static_cast<std::size_t>(nf));
  for (const auto& tet : mesh_.tets) {
    for (int a = 0; a < 4; ++a) {
      const int u = natural[static_cast<std::size_t>(tet[static_cast<std::size_t>(a)])];
      if (u < 0) continue;
      for (int b = 0; b < 4; ++b) {
        const int v = natural[static_cast<std::size_t>(tet[static_cast<std::size_t>(b)])];
        if (v >= 0 && v != u) adj[static_cast<std::size_t>(u)].push_back(v);
      }
    }
  }
  for (auto& list : adj) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }

  // Fill-reducing ordering.
  OrderingResult best;
  const std::vector<Ordering> candidates =
      options.ordering == Ordering::kAuto
          ? std::vector<Ordering>{Ordering::kAmd, Ordering::kMetis, Ordering::kNestedDissection}
          : std::vector<Ordering>{options.ordering};
  for (Ordering o : candidates) {
    OrderingResult r = analyse_ordering(o, adj, source);
    if (r.flops < best.flops) best = std::move(r);
  }
  prediction_ = {best.ordering, best.flops, best.nnz_l};

  // DOF map.
  node_dof_.assign(static_cast<std::size_t>(n), -1);
  std::vector<int> position(static_cast<std::size_t>(nf));  // natural free index -> position
  free_nodes_.resize(static_cast<std::size_t>(nf));
  for (int k = 0; k < nf; ++k) {
    const int nat = best.node_order[static_cast<std::size_t>(k)];
    position[static_cast<std::size_t>(nat)] = k;
    free_nodes_[static_cast<std::size_t>(k)] = free_natural[static_cast<std::size_t>(nat)];
    node_dof_[static_cast<std::size_t>(free_natural[static_cast<std::size_t>(nat)])] = 3 * k;
  }

  // Lower-triangular block pattern in DOF order: column node c holds its
  // diagonal block, then the blocks of its neighbours r > c in ascending order.
  std::vector<std::vector<int>> lower(static_cast<std::size_t>(nf));
  for (int nat = 0; nat < nf; ++nat) {
    const int c = position[static_cast<std::size_t>(nat)];
    for (int nb : adj[static_cast<std::size_t>(nat)]) {
      const int r = position[static_cast<std::size_t>(nb)];
      if (r > c) lower[static_cast<std::size_t>(c)].push_back(r);
    }
  }
  for (auto& list : lower) std::sort(list.begin(), list.end());
  col_ptr_.assign(static_cast<std::size_t>(3 * nf) + 1, 0);
  for (int c = 0; c < nf; ++c) {
    for (int d = 0; d < 3; ++d) {
      for (int e = d; e < 3; ++e) row_idx_.push_back(3 * c + e);
      for (int r : lower[static_cast<std::size_t>(c)]) {
        for (int e = 0; e < 3; ++e) row_idx_.push_back(3 * r + e);
      }
      col_ptr_[static_cast<std::size_t>(3 * c + d + 1)] = static_cast<int>(row_idx_.size());
    }
  }
  if (row_idx_.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw core::InputError(fmt::format("{}: stiffness matrix too large for 32-bit indices", source));
  }

  // Scatter map. pos[d] is chosen so that values[pos[d] + i] is entry
  // (3·row_node + i, 3·col_node + d).
  auto block_position = [&](int row_node, int col_node, int d) {
    const int column = 3 * col_node + d;
    const int start = col_ptr_[static_cast<std::size_t>(column)];
    if (row_node == col_node) return start - d;  // diagonal block: rows d..2 first
    const auto& list = lower[static_cast<std::size_t>(col_node)];
    const auto it = std::lower_bound(list.begin(), list.end(), row_node);
    SOFTGRASP_INVARIANT(it != list.end() && *it == row_node);
    return start + (3 - d) + 3 * static_cast<int>(it - list.begin());
  };
  scatter_offset_.assign(mesh_.tets.size() + 1, 0);
  for (std::size_t t = 0; t < mesh_.tets.size(); ++t) {
    const auto& tet = mesh_.tets[t];
    for (int a = 0; a < 4; ++a) {
      const int pa = node_dof_[static_cast<std::size_t>(tet[static_cast<std::size_t>(a)])];
      if (pa < 0) continue;
      for (int b = a; b < 4; ++b) {
        const int pb = node_dof_[static_cast<std::size_t>(tet[static_cast<std::size_t>(b)])];
        if (pb < 0) continue;
        BlockScatter s;
        // Row node = the one later in DOF order (lower triangle).
        const bool a_is_row = pa >= pb;
        s.row = static_cast<std::uint8_t>(a_is_row ? a : b);
        s.col = static_cast<std::uint8_t>(a_is_row ? b : a);
        const int row_node = (a_is_row ? pa : pb) / 3;
        const int col_node = (a_is_row ? pb : pa) / 3;
        for (int d = 0; d < 3; ++d)
          s.pos[static_cast<std::size_t>(d)] = block_position(row_node, col_node, d);
        scatter_.push_back(s);
      }
    }
    scatter_offset_[t + 1] = scatter_.size();
  }
}

}  // namespace softgrasp::fem
