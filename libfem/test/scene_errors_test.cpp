// Bad scenes give a core::InputError naming the file, the key path and the
// expected form; good variants of each form load.

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <string_view>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/mesh_io.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/fem/surface.hpp"
#include "softgrasp/test_support/test_files.hpp"

namespace softgrasp::fem {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

/// A scratch directory for scene files, one per test process (removed at
/// exit when every test passed).
fs::path scratch() {
  static const test_support::ScratchRoot root(fs::temp_directory_path() /
                                              ("softgrasp-scene-test-" + std::to_string(::getpid())));
  return root.path();
}

fs::path write_file(const std::string& name, std::string_view text) {
  const fs::path p = scratch() / name;
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

const std::string& liver_msh() {
  static const std::string p = test_support::scene_file("liver.msh").string();
  return p;
}

/// A valid scene on the shipped liver mesh with one part replaced.
struct Parts {
  std::string mesh = "mesh: " + liver_msh() + "\n";
  std::string material = "material: {model: corotational, young_modulus: 1.0e5, poisson_ratio: 0.3}\n";
  std::string fixed = "fixed: {physical_group: fixed}\n";
  std::string candidates = "candidates: {auto: 20}\n";
  std::string features = "features: {auto: 75}\n";
  std::string extra;
  [[nodiscard]] std::string text() const { return mesh + material + fixed + candidates + features + extra; }
};

/// Loads `text` as scene file `name`; returns the core::InputError message, or
/// fails the test if it loads.
std::string error_of(std::string_view text, const std::string& name = "bad.yaml") {
  const fs::path p = write_file(name, text);
  try {
    (void)load_scene(p);
  } catch (const core::InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "scene loaded but should not have:\n" << text;
  return {};
}

/// The message starts with the file, then the key path.
::testing::Matcher<std::string> names(const std::string& key, const std::string& file = "bad.yaml") {
  return HasSubstr((scratch() / file).string() + ": " + key + ": ");
}

TEST(SceneErrors, BoxWithFourNumbers) {
  Parts p;
  p.fixed = "fixed:\n  box: [0, 0, 0, 1]\n";
  const std::string msg = error_of(p.text());
  EXPECT_THAT(msg, AllOf(names("fixed.box"),
                         HasSubstr("expected 6 numbers [xmin, ymin, zmin, xmax, ymax, zmax], got 4"),
                         HasSubstr("(line 4)")));
}

TEST(SceneErrors, MessageNamesTheFileAsGiven) {
  Parts p;
  p.fixed = "fixed: {box: [0, 0, 0, 1]}\n";
  const std::string msg = error_of(p.text(), "liver.yaml");
  EXPECT_THAT(
      msg,
      HasSubstr("liver.yaml: fixed.box: expected 6 numbers [xmin, ymin, zmin, xmax, ymax, zmax], got 4"));
}

TEST(SceneErrors, UnknownTopLevelKeyIsATypo) {
  Parts p;
  p.extra = "fixd: {nodes: [1, 2, 3]}\n";
  EXPECT_THAT(error_of(p.text()),
              AllOf(names("fixd"), HasSubstr("unknown key"), HasSubstr("did you mean 'fixed'?")));
}

TEST(SceneErrors, UnknownMaterialKey) {
  Parts p;
  p.material = "material: {model: linear, youngs_modulus: 1e5, young_modulus: 1e5, poisson_ratio: 0.3}\n";
  EXPECT_THAT(error_of(p.text()), AllOf(names("material.youngs_modulus"), HasSubstr("unknown key"),
                                        HasSubstr("'young_modulus'")));
}

TEST(SceneErrors, UnknownSelectionForm) {
  Parts p;
  p.fixed = "fixed: {group: fixed}\n";
  EXPECT_THAT(error_of(p.text()),
              AllOf(names("fixed.group"), HasSubstr("unknown key"), HasSubstr("nodes, physical_group, box")));
}

TEST(SceneErrors, TwoFormsInOneSelection) {
  Parts p;
  p.candidates = "candidates: {auto: 3, box: [0, 0, 0, 1, 1, 1]}\n";
  EXPECT_THAT(error_of(p.text()), AllOf(names("candidates"), HasSubstr("expected exactly one of {auto: N}")));
}

TEST(SceneErrors, AutoIsNotAllowedForFixed) {
  Parts p;
  p.fixed = "fixed: {auto: 5}\n";
  EXPECT_THAT(error_of(p.text()), AllOf(names("fixed.auto"), HasSubstr("unknown key")));
}

TEST(SceneErrors, AutoCannotBeCombinedInAList) {
  Parts p;
  p.candidates = "candidates: [{auto: 5}, {physical_group: free_surface}]\n";
  EXPECT_THAT(error_of(p.text()), AllOf(names("candidates[0].auto"), HasSubstr("cannot be combined")));
}

TEST(SceneErrors, NodeTagNotInMesh) {
  Parts p;
  p.fixed = "fixed: {nodes: [1, 999999, 3]}\n";
  EXPECT_THAT(error_of(p.text()),
              AllOf(names("fixed.nodes[1]"), HasSubstr("node tag 999999 is not in mesh liver.msh")));
}

TEST(SceneErrors, NodeTagNotAnInteger) {
  Parts p;
  p.fixed = "fixed: {nodes: [1, 2.5, 3]}\n";
  EXPECT_THAT(error_of(p.text()),
              AllOf(names("fixed.nodes[1]"), HasSubstr("expected an integer node tag, got '2.5'")));
}

TEST(SceneErrors, NodeListedTwice) {
  Parts p;
  p.fixed = "fixed: {nodes: [1, 2, 1]}\n";
  EXPECT_THAT(error_of(p.text()), AllOf(names("fixed.nodes[2]"), HasSubstr("listed twice")));
}

TEST(SceneErrors, EmptyNodeList) {
  Parts p;
  p.fixed = "fixed: {nodes: []}\n";
  EXPECT_THAT(error_of(p.text()),
              AllOf(names("fixed.nodes"), HasSubstr("expected a non-empty list of node tags")));
}

TEST(SceneErrors, EmptyFixedIsRigidMotion) {
  Parts p;
  p.fixed = "fixed: []\n";
  EXPECT_THAT(error_of(p.text()), AllOf(names("fixed"), HasSubstr("non-empty list")));
  p.fixed = "fixed:\n";
  EXPECT_THAT(error_of(p.text()),
              AllOf(names("fixed"), HasSubstr("expected exactly one of"), HasSubstr("got nothing")));
}

TEST(SceneErrors, TooFewFixedNodesLeaveRigidMotion) {
  Parts p;
  p.fixed = "fixed: {nodes: [1, 2]}\n";
  EXPECT_THAT(error_of(p.text()), AllOf(names("fixed"), HasSubstr("2 fixed node(s)"),
                                        HasSubstr("at least 3 non-collinear fixed nodes")));
}

TEST(SceneErrors, CollinearFixedNodesLeaveRigidMotion) {
  // Three nodes on the beam's edge y = z = 0 are collinear.
  const TetMesh beam = read_mesh(test_support::scene_file("beam.msh"));
  std::vector<Tag> line;
  for (Index i = 0; i < beam.num_nodes() && line.size() < 4; ++i) {
    if (beam.nodes(1, i) == 0.0 && beam.nodes(2, i) == 0.0) line.push_back(beam.node_tags[i]);
  }
  ASSERT_EQ(line.size(), 4u);
  Parts p;
  p.mesh = "mesh: " + test_support::scene_file("beam.msh").string() + "\n";
  p.fixed = fmt::format("fixed: {{nodes: [{}, {}, {}, {}]}}\n", line[0], line[1], line[2], line[3]);
  EXPECT_THAT(error_of(p.text()), AllOf(names("fixed"), HasSubstr("collinear")));
}

TEST(SceneErrors, BoxSelectingNoNode) {
  Parts p;
  p.fixed = "fixed: {box: [1, 1, 1, 2, 2, 2]}\n";
  EXPECT_THAT(error_of(p.text()), AllOf(names("fixed.box"), HasSubstr("the box selects no node"),
                                        HasSubstr("bounding box is [")));
}

TEST(SceneErrors, BoxWithMinAboveMax) {
  Parts p;
  p.fixed = "fixed: {box: [0.1, -1, -1, -0.1, 1, 1]}\n";
  EXPECT_THAT(error_of(p.text()), AllOf(names("fixed.box"), HasSubstr("xmin = 0.1 > xmax = -0.1")));
}

TEST(SceneErrors, BoxWithANonNumber) {
  Parts p;
  p.fixed = "fixed: {box: [0, 0, zero, 1, 1, 1]}\n";
  EXPECT_THAT(error_of(p.text()),
              AllOf(names("fixed.box[2]"), HasSubstr("expected a finite number, got 'zero'")));
}

TEST(SceneErrors, UnknownPhysicalGroupListsTheMeshsGroups) {
  Parts p;
  p.fixed = "fixed: {physical_group: base}\n";
  EXPECT_THAT(error_of(p.text()), AllOf(names("fixed.physical_group"), HasSubstr("no physical group 'base'"),
                                        HasSubstr("'fixed', 'free_surface', 'liver'")));
}

TEST(SceneErrors, FewerFeaturesThanCandidates) {
  Parts p;
  p.features = "features: {auto: 20}\n";
  EXPECT_THAT(error_of(p.text()), AllOf(names("features"), HasSubstr("20 features for 20 candidates"),
                                        HasSubstr("n_f > n_g"), HasSubstr("Proposition 1")));
}

TEST(SceneErrors, AutoCountBeyondThePool) {
  Parts p;
  p.candidates = "candidates: {auto: 100000}\n";
  EXPECT_THAT(error_of(p.text()),
              AllOf(names("candidates.auto"), HasSubstr("expected N in [1, 308]"),
                    HasSubstr("surface nodes that are not fixed"), HasSubstr("got 100000")));
  p.candidates = "candidates: {auto: 0}\n";
  EXPECT_THAT(error_of(p.text()), AllOf(names("candidates.auto"), HasSubstr("got 0")));
  p.candidates = "candidates: {auto: many}\n";
  EXPECT_THAT(error_of(p.text()),
              AllOf(names("candidates.auto"), HasSubstr("expected a positive integer N")));
}

TEST(SceneErrors, AutoClearanceChecks) {
  Parts p;
  p.candidates = "candidates: {auto: 20, clearance: -0.01}\n";
  EXPECT_THAT(error_of(p.text()),
              AllOf(names("candidates.clearance"), HasSubstr("expected a distance >= 0")));
  p.candidates = "candidates: {auto: 20, clearance: far}\n";
  EXPECT_THAT(error_of(p.text()), names("candidates.clearance"));
  // Only with auto.
  p.candidates = "candidates: {box: [0, 0, 0, 1, 1, 1], clearance: 0.01}\n";
  EXPECT_THAT(error_of(p.text()), AllOf(names("candidates"), HasSubstr("expected exactly one of")));
  // A clearance no surface node meets leaves an empty pool, and says so.
  p.candidates = "candidates: {auto: 20, clearance: 1.0}\n";
  EXPECT_THAT(error_of(p.text()), AllOf(names("candidates.auto"), HasSubstr("expected N in [1, 0]"),
                                        HasSubstr("at least 1 m from every fixed node")));
}

// {auto: N, clearance: d}: every sampled point is at least d from every
// fixed node; d = 0 is the plain {auto: N}.
TEST(SceneAuto, ClearanceKeepsSampledPointsAwayFromTheFixedRegion) {
  Parts p;
  const Scene plain = load_scene(write_file("plain.yaml", p.text()));
  p.candidates = "candidates: {auto: 20, clearance: 0}\n";
  const Scene zero = load_scene(write_file("zero.yaml", p.text()));
  EXPECT_EQ(zero.candidate_nodes, plain.candidate_nodes);
  const auto nearest_fixed = [](const Scene& s, Index i) {
    double d = 1e300;
    for (const Index f : s.fixed_nodes) d = std::min(d, (s.mesh.nodes.col(f) - s.mesh.nodes.col(i)).norm());
    return d;
  };
  double closest_plain = 1e300;
  for (const Index c : plain.candidate_nodes)
    closest_plain = std::min(closest_plain, nearest_fixed(plain, c));
  ASSERT_LT(closest_plain, 0.03) << "the test needs a plain candidate closer than the clearance";
  p.candidates = "candidates: {auto: 20, clearance: 0.03}\n";
  const Scene clear = load_scene(write_file("clear.yaml", p.text()));
  ASSERT_EQ(clear.candidate_nodes.size(), 20u);
  for (const Index c : clear.candidate_nodes) EXPECT_GE(nearest_fixed(clear, c), 0.03);
  // Features still cover the whole free surface (no clearance there).
  EXPECT_EQ(clear.feature_nodes.size(), 75u);
}

/// Tags of a liver node that is interior, and of one in the fixed patch.
struct LiverTags {
  Tag interior = -1;
  Tag fixed = -1;
};

LiverTags liver_tags() {
  const TetMesh mesh = read_mesh(liver_msh());
  const SurfaceMesh surface = extract_surface(mesh);
  const std::set<Index> on_surface(surface.nodes.begin(), surface.nodes.end());
  LiverTags t;
  for (Index i = 0; i < mesh.num_nodes() && t.interior < 0; ++i) {
    if (!on_surface.contains(i)) t.interior = mesh.node_tags[i];
  }
  t.fixed = mesh.node_tags[mesh.node_groups.at("fixed").front()];
  return t;
}

TEST(SceneErrors, CandidateNotOnTheSurface) {
  const LiverTags t = liver_tags();
  ASSERT_GT(t.interior, 0);
  Parts p;
  p.candidates = fmt::format("candidates: {{nodes: [{}]}}\n", t.interior);
  EXPECT_THAT(error_of(p.text()),
              AllOf(names("candidates.nodes[0]"),
                    HasSubstr(fmt::format("node tag {} is not on the surface", t.interior))));
}

TEST(SceneErrors, FeatureInTheFixedRegion) {
  const LiverTags t = liver_tags();
  Parts p;
  p.features = fmt::format("features: [{{auto: 75}}]\n");  // auto alone only
  EXPECT_THAT(error_of(p.text()), names("features[0].auto"));
  p.features = fmt::format("features: {{nodes: [{}]}}\n", t.fixed);
  EXPECT_THAT(error_of(p.text()),
              AllOf(names("features.nodes[0]"), HasSubstr(fmt::format("node tag {} is fixed", t.fixed))));
}

TEST(SceneErrors, GroupWithoutFreeSurfaceNodes) {
  Parts p;
  p.candidates = "candidates: {physical_group: fixed}\n";
  EXPECT_THAT(error_of(p.text()), AllOf(names("candidates.physical_group"),
                                        HasSubstr("contains no surface node that is not fixed")));
}

TEST(SceneErrors, MaterialChecks) {
  Parts p;
  p.material = "material: {model: elastic, young_modulus: 1e5, poisson_ratio: 0.3}\n";
  EXPECT_THAT(error_of(p.text()), AllOf(names("material.model"), HasSubstr("got 'elastic'"),
                                        HasSubstr("linear, corotational or neohookean")));
  p.material = "material: {model: linear, young_modulus: 1e5, poisson_ratio: 0.5}\n";
  EXPECT_THAT(error_of(p.text()),
              AllOf(names("material.poisson_ratio"), HasSubstr("in [0, 0.4999], got 0.5")));
  p.material = "material: {model: linear, young_modulus: -3, poisson_ratio: 0.3}\n";
  EXPECT_THAT(error_of(p.text()),
              AllOf(names("material.young_modulus"), HasSubstr("in [1, 1e+12] Pa, got -3")));
  p.material = "material: {model: linear, young_modulus: soft, poisson_ratio: 0.3}\n";
  EXPECT_THAT(error_of(p.text()),
              AllOf(names("material.young_modulus"), HasSubstr("finite number, got 'soft'")));
  p.material = "material: {model: linear, young_modulus: 1e5, poisson_ratio: 0.3, density: 0}\n";
  EXPECT_THAT(error_of(p.text()),
              AllOf(names("material.density"), HasSubstr("in [1, 100000] kg/m^3, got 0")));
  p.material = "material: {model: linear, poisson_ratio: 0.3}\n";
  EXPECT_THAT(error_of(p.text()),
              AllOf(names("material.young_modulus"), HasSubstr("missing (expected {model:")));
  p.material = "material: linear\n";
  EXPECT_THAT(error_of(p.text()), AllOf(names("material"), HasSubstr("expected {model:")));
}

TEST(SceneErrors, ImplausibleMaterialValuesNameTheirRange) {
  Parts p;
  for (const char* e : {"1e305", "1e-300", "0.5", "2e12"}) {
    p.material = fmt::format("material: {{model: linear, young_modulus: {}, poisson_ratio: 0.3}}\n", e);
    EXPECT_THAT(error_of(p.text()),
                AllOf(names("material.young_modulus"), HasSubstr("expected Young's modulus in [1, 1e+12] Pa"),
                      HasSubstr("(line 2)")))
        << e;
  }
  for (const char* nu : {"-0.2", "0.49999", "-0.99"}) {
    p.material = fmt::format("material: {{model: linear, young_modulus: 1e5, poisson_ratio: {}}}\n", nu);
    EXPECT_THAT(error_of(p.text()),
                AllOf(names("material.poisson_ratio"), HasSubstr("expected Poisson's ratio in [0, 0.4999]")))
        << nu;
  }
  for (const char* rho : {"1e-300", "1e300", "0.5"}) {
    p.material = fmt::format(
        "material: {{model: linear, young_modulus: 1e5, poisson_ratio: 0.3, density: {}}}\n", rho);
    EXPECT_THAT(error_of(p.text()),
                AllOf(names("material.density"), HasSubstr("expected a density in [1, 100000] kg/m^3")))
        << rho;
  }
  // The edges of each range are accepted.
  for (const char* m : {"young_modulus: 1, poisson_ratio: 0", "young_modulus: 1e12, poisson_ratio: 0.4999",
                        "young_modulus: 1e5, poisson_ratio: 0.3, density: 1",
                        "young_modulus: 1e5, poisson_ratio: 0.3, density: 1e5"}) {
    p.material = fmt::format("material: {{model: linear, {}}}\n", m);
    EXPECT_NO_THROW((void)load_scene(write_file("edge.yaml", p.text()))) << m;
  }
}

TEST(SceneErrors, MeshPathThatIsNoRegularFileIsNamedAsSuch) {
  Parts p;
  const fs::path dir = scratch() / "folder.msh";
  fs::create_directories(dir);
  p.mesh = "mesh: folder.msh\n";
  EXPECT_THAT(error_of(p.text()),
              AllOf(names("mesh"), HasSubstr("mesh file 'folder.msh': it is a directory")));
  const fs::path zero = scratch() / "zero.msh";
  fs::remove(zero);
  fs::create_symlink("/dev/zero", zero);
  p.mesh = "mesh: zero.msh\n";
  EXPECT_THAT(error_of(p.text()), AllOf(names("mesh"), HasSubstr("it is a character device"),
                                        HasSubstr("/dev/zero"), Not(HasSubstr("not found"))));
}

TEST(SceneErrors, SceneFileThatIsNoRegularFileIsNamedAsSuch) {
  EXPECT_THAT([] { (void)load_scene("/dev/null"); },
              ::testing::ThrowsMessage<core::InputError>(
                  AllOf(HasSubstr("/dev/null: cannot read scene file: it is a character device"),
                        Not(HasSubstr("expected a mapping")))));
  EXPECT_THAT(
      [] { (void)load_scene(scratch()); },
      ::testing::ThrowsMessage<core::InputError>(HasSubstr("cannot read scene file: it is a directory")));
}

TEST(SceneErrors, MissingRequiredKey) {
  Parts p;
  p.features.clear();
  EXPECT_THAT(error_of(p.text()),
              AllOf(names("features"), HasSubstr("missing (expected a mapping with keys mesh")));
}

TEST(SceneErrors, DuplicateKey) {
  Parts p;
  p.extra = "fixed: {physical_group: fixed}\n";
  EXPECT_THAT(error_of(p.text()), AllOf(names("fixed"), HasSubstr("duplicate key")));
}

TEST(SceneErrors, MissingMeshFile) {
  Parts p;
  p.mesh = "mesh: nope.msh\n";
  EXPECT_THAT(error_of(p.text()), AllOf(names("mesh"), HasSubstr("mesh file 'nope.msh': no such file"),
                                        HasSubstr((scratch() / "nope.msh").string())));
  // Raw bytes of the path (from the file) are escaped in the message.
  p.mesh = "mesh: \"box\\x1b\\x7f.msh\"\n";
  EXPECT_THAT(
      error_of(p.text()),
      AllOf(names("mesh"), HasSubstr("mesh file 'box\\x1b\\x7f.msh': no such file"), Not(HasSubstr("\x1b"))));
}

TEST(SceneErrors, MalformedMeshFileIsReportedThroughTheScene) {
  write_file("broken.msh", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 2 1 2\n");
  Parts p;
  p.mesh = "mesh: broken.msh\n";
  const std::string msg = error_of(p.text());
  EXPECT_THAT(msg, AllOf(names("mesh"), HasSubstr("broken.msh")));
}

TEST(SceneErrors, InvalidYamlSyntax) {
  EXPECT_THAT(error_of("mesh: [liver.msh\nmaterial: {\n"),
              AllOf(names("(yaml)"), HasSubstr("not valid YAML"), HasSubstr("(line ")));
}

TEST(SceneErrors, NotAMapping) {
  EXPECT_THAT(error_of("- mesh\n- material\n"),
              AllOf(names("(top level)"), HasSubstr("expected a mapping with keys")));
  EXPECT_THAT(error_of(""), AllOf(names("(top level)"), HasSubstr("got nothing")));
}

TEST(SceneErrors, MissingSceneFile) {
  try {
    (void)load_scene(scratch() / "does-not-exist.yaml");
    FAIL() << "loaded a missing file";
  } catch (const core::InputError& e) {
    EXPECT_THAT(std::string(e.what()),
                AllOf(HasSubstr("does-not-exist.yaml: cannot open scene file"), HasSubstr("no such file")));
  }
}

TEST(SceneErrors, SceneErrorIsAnInputError) {
  Parts p;
  p.fixed = "fixed: {box: [0]}\n";
  EXPECT_THROW((void)load_scene(write_file("input.yaml", p.text())), core::InputError);
}

// --- Good variants of each form --------------------------------------------

TEST(SceneForms, ExplicitListsBoxesAndUnions) {
  const TetMesh mesh = read_mesh(liver_msh());
  const SurfaceMesh surface = extract_surface(mesh);
  const std::vector<Index>& patch = mesh.node_groups.at("fixed");
  std::set<Index> fixed(patch.begin(), patch.end());
  std::vector<Tag> free_surface;
  for (Index i : surface.nodes) {
    if (!fixed.contains(i)) free_surface.push_back(mesh.node_tags[i]);
  }
  ASSERT_GE(free_surface.size(), 10u);

  Parts p;
  p.fixed = "fixed:\n  - {physical_group: fixed}\n  - {box: [-1, -1, -1, 1, 1, -0.031]}\n";
  p.candidates =
      fmt::format("candidates: {{nodes: [{}, {}, {}]}}\n", free_surface[0], free_surface[1], free_surface[2]);
  // Features may overlap candidates when listed explicitly.
  p.features = fmt::format("features: {{nodes: [{}, {}, {}, {}]}}\n", free_surface[2], free_surface[3],
                           free_surface[4], free_surface[5]);
  p.extra = "name: custom\ndescription: a test scene\n";
  const Scene s = load_scene(write_file("forms.yaml", p.text()));
  EXPECT_EQ(s.name, "custom");
  EXPECT_EQ(s.description, "a test scene");
  EXPECT_GE(s.fixed_nodes.size(), patch.size());
  EXPECT_EQ(s.tags_of(s.candidate_nodes),
            (std::vector<Tag>{free_surface[0], free_surface[1], free_surface[2]}));
  EXPECT_EQ(s.feature_nodes.size(), 4u);
  EXPECT_EQ(s.material.density, 1000.0) << "density defaults to 1000 kg/m^3";
}

TEST(SceneForms, GroupAndBoxPointsAreFilteredToTheFreeSurface) {
  Parts p;
  p.candidates = "candidates: {box: [0.05, -1, -1, 1, 1, 1]}\n";
  p.features = "features: {physical_group: liver}\n";  // the volume group: all nodes
  const Scene s = load_scene(write_file("filtered.yaml", p.text()));
  const std::set<Index> surface(s.surface.nodes.begin(), s.surface.nodes.end());
  const std::set<Index> fixed(s.fixed_nodes.begin(), s.fixed_nodes.end());
  ASSERT_FALSE(s.candidate_nodes.empty());
  for (Index i : s.candidate_nodes) {
    EXPECT_TRUE(surface.contains(i));
    EXPECT_FALSE(fixed.contains(i));
    EXPECT_GE(s.mesh.nodes(0, i), 0.05);
  }
  EXPECT_EQ(s.feature_nodes.size(), surface.size() - fixed.size());
}

TEST(SceneForms, MeshPathIsRelativeToTheSceneFile) {
  fs::create_directories(scratch() / "nested" / "meshes");
  fs::copy_file(liver_msh(), scratch() / "nested" / "meshes" / "organ.msh",
                fs::copy_options::overwrite_existing);
  Parts p;
  p.mesh = "mesh: meshes/organ.msh\n";
  const Scene s = load_scene(write_file("nested/organ.yaml", p.text()));
  EXPECT_EQ(s.name, "organ") << "the name defaults to the file's stem";
  EXPECT_EQ(s.mesh_path, scratch() / "nested" / "meshes" / "organ.msh");
  EXPECT_EQ(s.mesh.num_tets(), 1330);
}

TEST(SceneForms, ParseSceneFromText) {
  Parts p;
  const Scene s = parse_scene(p.text(), scratch() / "in-memory.yaml");
  EXPECT_EQ(s.name, "in-memory");
  EXPECT_EQ(s.candidate_nodes.size(), 20u);
  EXPECT_EQ(s.feature_nodes.size(), 75u);
}

}  // namespace
}  // namespace softgrasp::fem
