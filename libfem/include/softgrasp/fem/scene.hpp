#pragma once
// A scene: a tissue mesh with its material, fixed region, candidate grasp
// points and feature points, loaded from a YAML file (config/scenes/*.yaml;
// config/scenes/README.md documents every key).
//
//   name: liver                       # optional, default: the file's stem
//   description: ...                  # optional
//   mesh: liver.msh                   # relative to the scene file
//   material: {model: corotational, young_modulus: 100e3, poisson_ratio: 0.3, density: 1000}
//   fixed: {physical_group: fixed}    # | {nodes: [tags]} | {box: [xmin, ymin, zmin, xmax, ymax, zmax]}
//   candidates: {auto: 20}            # the same forms, plus {auto: N} and
//                                     # {auto: N, clearance: m} (>= m from every fixed node)
//   features: {auto: 75}
//
// A selection may also be a list of forms (their union), e.g.
// `fixed: [{physical_group: base}, {box: [...]}]`; `auto` stands alone.
//
// Rules (each violation is a core::InputError naming the file, the key path and
// the expected form, e.g.
// "liver.yaml: fixed.box: expected 6 numbers [xmin, ymin, zmin, xmax, ymax, zmax], got 4 (line 7)"):
//  - unknown keys, at the top level and inside material / selections, are
//    errors (a typo must not be silently ignored); so are duplicate keys;
//  - node tags must exist in the mesh; a box or group must select a node;
//  - fixed: every node of the group / box (interior nodes included); at
//    least 3 non-collinear nodes, else rigid-body motion is left;
//  - candidates and features are surface nodes that are not fixed: explicit
//    tags must satisfy that (error otherwise), groups and boxes are filtered
//    to it; {auto: N} takes N surface nodes by farthest-point sampling (with
//    clearance: only nodes at least that far from every fixed node), for
//    candidates over the free surface nodes, for features over the free
//    surface nodes that are not candidates (so automatic features are
//    distinct from automatic or listed candidates);
//  - explicit lists may overlap between candidates and features (a grasped
//    point may also be observed); no list may repeat a node;
//  - features must outnumber candidates (n_f > n_g, the paper's
//    Proposition 1: the selection QP over all candidates has a unique
//    solution only then).

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/material.hpp"
#include "softgrasp/fem/mesh.hpp"
#include "softgrasp/fem/surface.hpp"

namespace softgrasp::fem {

struct Scene {
  /// The scene file, as given to load_scene.
  std::filesystem::path path;
  /// The mesh file, resolved against the scene file's directory.
  std::filesystem::path mesh_path;
  /// `name`, or the scene file's stem.
  std::string name;
  /// `description`, or empty.
  std::string description;
  TetMesh mesh;
  /// Boundary surface of `mesh` (extracted once at load).
  SurfaceMesh surface;
  MaterialParams material;
  /// Internal indices of the fixed nodes (all three components held at
  /// zero), sorted ascending.
  std::vector<Index> fixed_nodes;
  /// Internal indices of the candidate grasp points: in the order listed, in
  /// farthest-point order for {auto: N}, ascending for a group or box.
  std::vector<Index> candidate_nodes;
  /// Internal indices of the feature points, ordered as candidate_nodes.
  std::vector<Index> feature_nodes;

  /// The mesh file tags of internal indices (user-facing ids).
  [[nodiscard]] std::vector<Tag> tags_of(const std::vector<Index>& indices) const;
};

/// Loads a scene file and its mesh. Throws core::InputError (also for errors in
/// the mesh file, whose core::InputError message it includes).
[[nodiscard]] Scene load_scene(const std::filesystem::path& path);

/// The same from YAML text; `path` names the scene in messages and anchors
/// the relative mesh path (it need not exist).
[[nodiscard]] Scene parse_scene(std::string_view yaml_text, const std::filesystem::path& path);

}  // namespace softgrasp::fem
