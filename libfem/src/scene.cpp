#include "softgrasp/fem/scene.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <utility>

#include "softgrasp/core/error.hpp"
#include "softgrasp/core/spelling.hpp"
#include "softgrasp/core/text.hpp"
#include "softgrasp/core/yaml_reader.hpp"
#include "softgrasp/fem/mesh_io.hpp"

namespace softgrasp::fem {
namespace {

namespace fs = std::filesystem;
using core::YamlReader;

constexpr std::string_view kSelectionForms =
    "{nodes: [tag, ...]}, {physical_group: name} or {box: [xmin, ymin, zmin, xmax, ymax, zmax]}";
constexpr std::string_view kPointForms =
    "{auto: N} (optionally {auto: N, clearance: m}), {nodes: [tag, ...]}, {physical_group: name} or {box: "
    "[xmin, ymin, zmin, xmax, ymax, zmax]}";
constexpr std::string_view kMaterialForm =
    "{model: linear|corotational|neohookean, young_modulus: Pa in [1, 1e12], poisson_ratio: [0, 0.4999], "
    "density: kg/m^3 in [1, 1e5] (optional)}";

enum class Role { kFixed, kCandidates, kFeatures };

MaterialParams parse_material(const YamlReader& r, const YAML::Node& n) {
  if (!n.IsMap())
    r.fail("material", n, fmt::format("expected {}, got {}", kMaterialForm, YamlReader::describe(n)));
  const auto e = r.entries(n, "material", {"model", "young_modulus", "poisson_ratio", "density"});
  for (std::string_view required : {"model", "young_modulus", "poisson_ratio"}) {
    if (!e.contains(std::string(required))) {
      r.fail(fmt::format("material.{}", required), n, fmt::format("missing (expected {})", kMaterialForm));
    }
  }
  MaterialParams m;
  m.model = r.choice(e.at("model"), "material.model", kMaterialModelNames, parse_material_model);
  // "expected <what> in [min, max] <unit>, got v": the plausible ranges of material.hpp.
  const auto read = [&](const YAML::Node& node, const std::string& key, std::string_view what,
                        const PlausibleRange& range) {
    const double v = r.number(node, key);
    if (!range.contains(v)) {
      r.fail(key, node,
             fmt::format("expected {} in [{:g}, {:g}]{}{}, got {:g}", what, range.min, range.max,
                         range.unit.empty() ? "" : " ", range.unit, v));
    }
    return v;
  };
  m.young_modulus =
      read(e.at("young_modulus"), "material.young_modulus", "Young's modulus", kPlausibleYoungModulus);
  m.poisson_ratio =
      read(e.at("poisson_ratio"), "material.poisson_ratio", "Poisson's ratio", kPlausiblePoissonRatio);
  if (const auto it = e.find("density"); it != e.end()) {
    m.density = read(it->second, "material.density", "a density", kPlausibleDensity);
  }
  return m;
}

/// Everything selections are resolved against.
struct MeshInfo {
  const TetMesh& mesh;
  std::vector<bool> on_surface;
  std::vector<bool> fixed;
  std::vector<bool> candidate;
  std::string mesh_name;

  [[nodiscard]] bool usable_point(Index i) const {
    return on_surface[static_cast<std::size_t>(i)] && !fixed[static_cast<std::size_t>(i)];
  }
  [[nodiscard]] std::string bbox() const {
    const Eigen::Vector3d lo = mesh.nodes.rowwise().minCoeff();
    const Eigen::Vector3d hi = mesh.nodes.rowwise().maxCoeff();
    return fmt::format("[{:.4g}, {:.4g}, {:.4g}, {:.4g}, {:.4g}, {:.4g}]", lo.x(), lo.y(), lo.z(), hi.x(),
                       hi.y(), hi.z());
  }
};

std::string_view role_key(Role role) {
  switch (role) {
    case Role::kFixed:
      return "fixed";
    case Role::kCandidates:
      return "candidates";
    case Role::kFeatures:
      return "features";
  }
  return "?";
}

/// Keeps the usable points (free surface nodes) of a group or box selection.
std::vector<Index> usable_points(const YamlReader& r, const MeshInfo& info, const std::vector<Index>& all,
                                 const std::string& key, const YAML::Node& at, std::string_view what) {
  std::vector<Index> out;
  for (Index i : all) {
    if (info.usable_point(i)) out.push_back(i);
  }
  if (out.empty()) {
    r.fail(key, at,
           fmt::format("{} contains no surface node that is not fixed ({} nodes, none usable)", what,
                       all.size()));
  }
  return out;
}

/// One selection form (a mapping with exactly one key) -> internal indices.
std::vector<Index> resolve_form(const YamlReader& r, const YAML::Node& n, const std::string& key, Role role,
                                const MeshInfo& info, bool in_list) {
  const bool points = role != Role::kFixed;
  const std::string_view forms = points && !in_list ? kPointForms : kSelectionForms;
  // {auto: N, clearance: m} is the one form with a second key.
  const bool auto_with_clearance = points && n.IsMap() && n.size() == 2 && n["auto"] && n["clearance"];
  if (!n.IsMap() || (n.size() != 1 && !auto_with_clearance)) {
    r.fail(key, n, fmt::format("expected exactly one of {}, got {}", forms, YamlReader::describe(n)));
  }
  std::vector<std::string_view> allowed = {"nodes", "physical_group", "box"};
  if (points) allowed.insert(allowed.begin(), "auto");
  if (auto_with_clearance) allowed.emplace_back("clearance");
  const auto e = r.entries(n, key, allowed);
  const auto& [form, value] = auto_with_clearance ? *e.find("auto") : *e.begin();
  const std::string fkey = key + "." + form;
  const TetMesh& mesh = info.mesh;

  if (form == "nodes") {
    if (!value.IsSequence() || value.size() == 0) {
      r.fail(fkey, value,
             fmt::format("expected a non-empty list of node tags [tag, ...], got {}",
                         YamlReader::describe(value)));
    }
    std::vector<Index> out;
    std::set<Index> seen;
    for (std::size_t k = 0; k < value.size(); ++k) {
      const std::string ekey = fmt::format("{}[{}]", fkey, k);
      const Tag tag = r.integer(value[k], ekey, "an integer node tag");
      const std::optional<Index> i = mesh.node_index(tag);
      if (!i) r.fail(ekey, value[k], fmt::format("node tag {} is not in mesh {}", tag, info.mesh_name));
      if (!seen.insert(*i).second) r.fail(ekey, value[k], fmt::format("node tag {} is listed twice", tag));
      if (points && !info.on_surface[static_cast<std::size_t>(*i)]) {
        r.fail(
            ekey, value[k],
            fmt::format("node tag {} is not on the surface ({} must be surface nodes)", tag, role_key(role)));
      }
      if (points && info.fixed[static_cast<std::size_t>(*i)]) {
        r.fail(ekey, value[k],
               fmt::format("node tag {} is fixed ({} must be free surface nodes)", tag, role_key(role)));
      }
      out.push_back(*i);
    }
    return out;
  }

  if (form == "physical_group") {
    const std::string group = r.text(value, fkey, "the name of a physical group of the mesh");
    const auto it = mesh.node_groups.find(group);
    if (it == mesh.node_groups.end()) {
      // The names come from the mesh file: quoted, raw bytes escaped.
      std::vector<std::string> quoted;
      for (const auto& [name, nodes] : mesh.node_groups) quoted.push_back(core::quote_token(name));
      const std::vector<std::string_view> names(quoted.begin(), quoted.end());
      r.fail(fkey, value,
             fmt::format("mesh {} has no physical group {} (it has: {})", info.mesh_name,
                         core::quote_token(group),
                         names.empty() ? std::string("none") : core::join_words(names)));
    }
    if (it->second.empty())
      r.fail(fkey, value, fmt::format("physical group {} has no node", core::quote_token(group)));
    if (!points) return it->second;
    return usable_points(r, info, it->second, fkey, value,
                         fmt::format("physical group {}", core::quote_token(group)));
  }

  if (form == "box") {
    if (!value.IsSequence() || value.size() != 6) {
      r.fail(fkey, value,
             fmt::format("expected 6 numbers [xmin, ymin, zmin, xmax, ymax, zmax], got {}",
                         value.IsSequence() ? std::to_string(value.size()) : YamlReader::describe(value)));
    }
    std::array<double, 6> b{};
    for (std::size_t k = 0; k < 6; ++k) b[k] = r.number(value[k], fmt::format("{}[{}]", fkey, k));
    for (int d = 0; d < 3; ++d) {
      if (b[d] > b[d + 3]) {
        r.fail(fkey, value,
               fmt::format("expected [xmin, ymin, zmin, xmax, ymax, zmax] with min <= max, but {}min = {} > "
                           "{}max = {}",
                           "xyz"[d], b[d], "xyz"[d], b[d + 3]));
      }
    }
    std::vector<Index> all;
    for (Index i = 0; i < mesh.num_nodes(); ++i) {
      const auto p = mesh.nodes.col(i);
      if (p.x() >= b[0] && p.y() >= b[1] && p.z() >= b[2] && p.x() <= b[3] && p.y() <= b[4] &&
          p.z() <= b[5]) {
        all.push_back(i);
      }
    }
    if (all.empty()) {
      r.fail(fkey, value,
             fmt::format("the box selects no node (the mesh's bounding box is {})", info.bbox()));
    }
    if (!points) return all;
    return usable_points(r, info, all, fkey, value, "the box");
  }

  // auto: N evenly spread free surface nodes by farthest-point sampling.
  if (in_list) r.fail(fkey, value, "auto cannot be combined with other forms in a list; use {auto: N} alone");
  const long long count = r.integer(value, fkey, "a positive integer N");
  // clearance: no sampled point nearer than this to a fixed node (m). A
  // grasp a few millimetres from a clamp cannot move without crushing the
  // elements in between (config/scenes/README.md, "tissue").
  double clearance = 0.0;
  if (auto_with_clearance) {
    const std::string ckey = key + ".clearance";
    const YAML::Node& c = e.at("clearance");
    clearance = r.number(c, ckey);
    if (!std::isfinite(clearance) || clearance < 0.0) {
      r.fail(ckey, c, fmt::format("expected a distance >= 0 (m), got {}", clearance));
    }
  }
  std::vector<Index> fixed_nodes;
  if (clearance > 0.0) {
    for (Index f = 0; f < mesh.num_nodes(); ++f) {
      if (info.fixed[static_cast<std::size_t>(f)]) fixed_nodes.push_back(f);
    }
  }
  const auto clear_of_fixed = [&](Index i) {
    return std::none_of(fixed_nodes.begin(), fixed_nodes.end(), [&](Index f) {
      return (mesh.nodes.col(f) - mesh.nodes.col(i)).squaredNorm() < clearance * clearance;
    });
  };
  std::vector<Index> pool;
  for (Index i = 0; i < mesh.num_nodes(); ++i) {
    if (info.usable_point(i) && !(role == Role::kFeatures && info.candidate[static_cast<std::size_t>(i)]) &&
        clear_of_fixed(i)) {
      pool.push_back(i);
    }
  }
  std::string pool_name = role == Role::kFeatures ? "surface nodes that are neither fixed nor candidates"
                                                  : "surface nodes that are not fixed";
  if (clearance > 0.0) pool_name += fmt::format(" and at least {} m from every fixed node", clearance);
  if (count < 1 || static_cast<std::size_t>(count) > pool.size()) {
    r.fail(fkey, value,
           fmt::format("expected N in [1, {}] (the mesh has {} {}), got {}", pool.size(), pool.size(),
                       pool_name, count));
  }
  return farthest_point_sampling(mesh.nodes, pool, static_cast<int>(count));
}

/// A selection: one form, or a list of forms (their union, in order).
std::vector<Index> resolve_selection(const YamlReader& r, const YAML::Node& n, Role role,
                                     const MeshInfo& info) {
  const std::string key(role_key(role));
  if (!n.IsSequence()) return resolve_form(r, n, key, role, info, /*in_list=*/false);
  if (n.size() == 0) {
    r.fail(key, n,
           fmt::format("expected {} or a non-empty list of them, got an empty list",
                       role == Role::kFixed ? kSelectionForms : kPointForms));
  }
  std::vector<Index> out;
  std::set<Index> seen;
  for (std::size_t k = 0; k < n.size(); ++k) {
    for (Index i : resolve_form(r, n[k], fmt::format("{}[{}]", key, k), role, info, /*in_list=*/true)) {
      if (seen.insert(i).second) out.push_back(i);
    }
  }
  return out;
}

/// Three non-collinear fixed nodes remove rigid-body motion.
void check_rigid_motion_removed(const YamlReader& r, const YAML::Node& at, const TetMesh& mesh,
                                const std::vector<Index>& fixed) {
  const std::string hint = "need at least 3 non-collinear fixed nodes, else the body can move rigidly";
  if (fixed.size() < 3) r.fail("fixed", at, fmt::format("{} fixed node(s); {}", fixed.size(), hint));
  const Eigen::Vector3d p0 = mesh.nodes.col(fixed.front());
  Eigen::Vector3d p1 = p0;
  for (Index i : fixed) {
    if ((mesh.nodes.col(i) - p0).squaredNorm() > (p1 - p0).squaredNorm()) p1 = mesh.nodes.col(i);
  }
  const double length = (p1 - p0).norm();
  double off_line = 0.0;
  if (length > 0.0) {
    const Eigen::Vector3d dir = (p1 - p0) / length;
    for (Index i : fixed) {
      const Eigen::Vector3d rel = mesh.nodes.col(i) - p0;
      off_line = std::max(off_line, (rel - rel.dot(dir) * dir).norm());
    }
  }
  if (!(off_line > 1e-9 * length)) {
    r.fail("fixed", at, fmt::format("the {} fixed nodes are collinear; {}", fixed.size(), hint));
  }
}

Scene parse(const YamlReader& r, const YAML::Node& root, const fs::path& path) {
  constexpr std::string_view kExpectedTop =
      "expected a mapping with keys mesh, material, fixed, candidates, features (and optionally name, "
      "description)";
  if (!root.IsMap())
    r.fail("(top level)", root, fmt::format("{}, got {}", kExpectedTop, YamlReader::describe(root)));
  const auto top =
      r.entries(root, "", {"name", "description", "mesh", "material", "fixed", "candidates", "features"});
  for (std::string_view required : {"mesh", "material", "fixed", "candidates", "features"}) {
    if (!top.contains(std::string(required))) r.fail(required, fmt::format("missing ({})", kExpectedTop));
  }

  Scene scene;
  scene.path = path;
  scene.name = path.stem().string();
  if (const auto it = top.find("name"); it != top.end()) scene.name = r.text(it->second, "name", "a name");
  if (const auto it = top.find("description"); it != top.end()) {
    scene.description = r.text_or_empty(it->second, "description", "text");
    while (!scene.description.empty() &&
           (scene.description.back() == '\n' || scene.description.back() == ' ')) {
      scene.description.pop_back();
    }
  }
  scene.material = parse_material(r, top.at("material"));

  // Mesh, relative to the scene file.
  const YAML::Node& mesh_node = top.at("mesh");
  const fs::path mesh_rel = r.text(mesh_node, "mesh", "a mesh file path (relative to the scene file)");
  scene.mesh_path = mesh_rel.is_absolute() ? mesh_rel : path.parent_path() / mesh_rel;
  if (const auto why = core::not_a_regular_file(scene.mesh_path)) {
    std::error_code ec;
    r.fail("mesh", mesh_node,
           fmt::format("mesh file '{}': {} (looked for {})", core::escaped(mesh_rel.string()),
                       core::escaped(*why), core::escaped(fs::absolute(scene.mesh_path, ec).string())));
  }
  try {
    scene.mesh = read_mesh(scene.mesh_path);
    scene.surface = extract_surface(scene.mesh);
  } catch (const core::InputError& e) {
    r.fail("mesh", mesh_node, e.what());
  }

  MeshInfo info{scene.mesh, {}, {}, {}, scene.mesh_path.filename().string()};
  const auto n = static_cast<std::size_t>(scene.mesh.num_nodes());
  info.on_surface.assign(n, false);
  info.fixed.assign(n, false);
  info.candidate.assign(n, false);
  for (Index i : scene.surface.nodes) info.on_surface[static_cast<std::size_t>(i)] = true;

  // Fixed region first: candidates and features exclude it.
  scene.fixed_nodes = resolve_selection(r, top.at("fixed"), Role::kFixed, info);
  std::sort(scene.fixed_nodes.begin(), scene.fixed_nodes.end());
  scene.fixed_nodes.erase(std::unique(scene.fixed_nodes.begin(), scene.fixed_nodes.end()),
                          scene.fixed_nodes.end());
  check_rigid_motion_removed(r, top.at("fixed"), scene.mesh, scene.fixed_nodes);
  for (Index i : scene.fixed_nodes) info.fixed[static_cast<std::size_t>(i)] = true;

  scene.candidate_nodes = resolve_selection(r, top.at("candidates"), Role::kCandidates, info);
  for (Index i : scene.candidate_nodes) info.candidate[static_cast<std::size_t>(i)] = true;
  scene.feature_nodes = resolve_selection(r, top.at("features"), Role::kFeatures, info);

  if (scene.feature_nodes.size() <= scene.candidate_nodes.size()) {
    r.fail("features", top.at("features"),
           fmt::format("{} features for {} candidates; the selection needs more features than candidates "
                       "(n_f > n_g, the paper's Proposition 1)",
                       scene.feature_nodes.size(), scene.candidate_nodes.size()));
  }
  return scene;
}

Scene parse_text(std::string_view text, const fs::path& path) {
  const YamlReader r(path.string());
  const YAML::Node root = r.parse(text);
  try {
    return parse(r, root, path);
  } catch (const YAML::Exception& e) {
    // yaml-cpp should not throw past the checks above; never let it escape
    // as anything but a core::InputError.
    throw core::InputError(fmt::format("{}: {}", r.file(), e.what()));
  }
}

}  // namespace

std::vector<Tag> Scene::tags_of(const std::vector<Index>& indices) const {
  std::vector<Tag> tags;
  tags.reserve(indices.size());
  for (Index i : indices) tags.push_back(mesh.node_tags.at(static_cast<std::size_t>(i)));
  return tags;
}

Scene load_scene(const fs::path& path) {
  return parse_text(core::read_file(path, "scene file", YamlReader::kMaxBytes), path);
}

Scene parse_scene(std::string_view yaml_text, const fs::path& path) { return parse_text(yaml_text, path); }

}  // namespace softgrasp::fem
