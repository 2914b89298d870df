// Malformed and invalid mesh files: each must give a core::InputError that names
// the file, the line or element, and the problem; none may crash.

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <ostream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "mesh_test_support.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/mesh_io.hpp"

namespace softgrasp::fem {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using testing::TempDir;

struct Case {
  std::string name;
  /// Files to write; the first one is read (with read_mesh).
  std::vector<std::pair<std::string, std::string>> files;
  /// Substrings the message must contain.
  std::vector<std::string> needles;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

std::string replaced(std::string text, std::string_view from, std::string_view to) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos)
    throw std::logic_error("test bug: '" + std::string(from) + "' not in the text");
  text.replace(at, from.size(), to);
  return text;
}

std::string truncated_after_line(const std::string& text, int lines) {
  std::size_t at = 0;
  for (int i = 0; i < lines; ++i) at = text.find('\n', at) + 1;
  return text.substr(0, at);
}

struct Node {
  Tag tag;
  double x, y, z;
};
struct Tet {
  Tag tag;
  Tag a, b, c, d;
};

std::string fmt_node(const Node& n) { return fmt::format("{} {} {} {}\n", n.tag, n.x, n.y, n.z); }

// MSH 2.2 with no physical groups: node i is on line 6 + i, element j on
// line 9 + #nodes + j.
std::string msh22(const std::vector<Node>& nodes, const std::vector<Tet>& tets) {
  std::string s = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n" + std::to_string(nodes.size()) + "\n";
  for (const auto& n : nodes) s += fmt_node(n);
  s += "$EndNodes\n$Elements\n" + std::to_string(tets.size()) + "\n";
  for (const auto& t : tets) {
    s += std::to_string(t.tag) + " 4 0 " + std::to_string(t.a) + " " + std::to_string(t.b) + " " +
         std::to_string(t.c) + " " + std::to_string(t.d) + "\n";
  }
  return s + "$EndElements\n";
}

const std::vector<Node> kUnitNodes{{1, 0, 0, 0}, {2, 1, 0, 0}, {3, 0, 1, 0}, {4, 0, 0, 1}};

const std::string kNode =
    "4 3 0 0\n"
    "# a TetGen comment line\n"
    "1 0 0 0 # origin\n"
    "2 1 0 0\n"
    "3 0 1 0\n"
    "4 0 0 1\n";
// TetGen convention: negative orientation.
const std::string kEle = "1 4 0\n1 1 3 2 4\n";

std::vector<Case> make_cases() {
  using namespace std::string_literals;
  const std::string base = testing::kTwoTetsMsh22;
  const std::string base41 = testing::kTwoTetsMsh41;
  std::vector<Case> c;
  // File level.
  c.push_back({"Binary41",
               {{"bad.msh", "$MeshFormat\n4.1 1 8\n\x01\x00\x00\x00\n$EndMeshFormat\n"s}},
               {"bad.msh:2: binary MSH is not supported; re-export", "-format msh41", "Mesh.Binary=0"}});
  c.push_back({"Binary22",
               {{"bad.msh", replaced(base, "2.2 0 8", "2.2 1 8")}},
               {"bad.msh:2: binary MSH is not supported"}});
  c.push_back({"Version40",
               {{"bad.msh", replaced(base, "2.2 0 8", "4 0 8")}},
               {"bad.msh:2: MSH version '4' is not supported"}});
  c.push_back(
      {"NotMsh", {{"bad.msh", "solid cube\nfacet normal 0 0 1\n"}}, {"bad.msh:1: not a Gmsh MSH file"}});
  c.push_back({"Png",
               {{"bad.msh", std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16)}},
               {"bad.msh:1: not a Gmsh MSH file"}});
  c.push_back({"EmptyFile", {{"bad.msh", ""}}, {"bad.msh: empty file"}});
  c.push_back({"OnlyFormat", {{"bad.msh", truncated_after_line(base, 3)}}, {"bad.msh: no $Nodes section"}});
  c.push_back(
      {"MissingElements", {{"bad.msh", truncated_after_line(base, 16)}}, {"bad.msh: no $Elements section"}});
  c.push_back({"StrayEndSection",
               {{"bad.msh", replaced(base, "$PhysicalNames\n", "$EndNodes\n$PhysicalNames\n")}},
               {"bad.msh:4: '$EndNodes' without a matching section start"}});
  c.push_back({"DataOutsideSection",
               {{"bad.msh", replaced(base, "$PhysicalNames\n", "12 13\n$PhysicalNames\n")}},
               {"bad.msh:4: expected a section header"}});
  c.push_back(
      {"UnterminatedUnknownSection",
       {{"bad.msh", base + "$NodeData\n1\n\"u\"\n"}},
       {"bad.msh:26: end of file inside the '$NodeData' section begun on line 24: missing '$EndNodeData'"}});
  c.push_back({"Partitioned",
               {{"bad.msh", replaced(base41, "$Entities", "$PartitionedEntities")}},
               {"bad.msh:12: partitioned MSH files are not supported"}});
  c.push_back({"UnquotedPhysicalName",
               {{"bad.msh", replaced(base, "\"tissue\"", "tissue")}},
               {"bad.msh:7: expected a quoted physical name"}});
  // Truncation and counts.
  c.push_back({"TruncatedInNodes",
               {{"bad.msh", truncated_after_line(base, 13)}},
               {"bad.msh:13: end of file inside $Nodes after 3 of the 5 nodes announced (truncated file?)"}});
  c.push_back({"TruncatedInElements",
               {{"bad.msh", truncated_after_line(base, 20)}},
               {"bad.msh:20: end of file inside $Elements after 2 of the 4 elements announced"}});
  c.push_back({"TruncatedMidLine",
               {{"bad.msh", truncated_after_line(base, 14) + "5 1 1"}},
               {"bad.msh:15: expected 4 values (node tag, x, y, z), found 3"}});
  c.push_back({"TruncatedBeforeEnd",
               {{"bad.msh", truncated_after_line(base, 22)}},
               {"bad.msh:22: end of file inside $Elements: missing $EndElements"}});
  c.push_back({"MissingEndNodes",
               {{"bad.msh", replaced(base, "$EndNodes\n", "")}},
               {"bad.msh:16: expected $EndNodes after the 5 nodes, found '$Elements'"}});
  c.push_back({"NodeCountTooSmall",
               {{"bad.msh", replaced(base, "$Nodes\n5\n", "$Nodes\n4\n")}},
               {"bad.msh:15: expected $EndNodes after the 4 nodes, found '5 1 1 1' (wrong count?)"}});
  c.push_back({"NodeCountTooLarge",
               {{"bad.msh", replaced(base, "$Nodes\n5\n", "$Nodes\n6\n")}},
               {"bad.msh:16: $Nodes ends ('$EndNodes') after 5 of the 6 nodes announced (wrong count"}});
  c.push_back({"ElementCountTooLarge",
               {{"bad.msh", replaced(base, "$Elements\n4\n", "$Elements\n7\n")}},
               {"bad.msh:23: $Elements ends ('$EndElements') after 4 of the 7 elements announced"}});
  c.push_back(
      {"HugeCount",
       {{"bad.msh", replaced(base, "$Nodes\n5\n", "$Nodes\n99999999999\n")}},
       {"bad.msh:10: number of nodes is 99999999999, more than the 144 bytes after this line can hold"}});
  c.push_back({"NegativeCount",
               {{"bad.msh", replaced(base, "$Elements\n4\n", "$Elements\n-4\n")}},
               {"bad.msh:18: number of elements is negative (-4)"}});
  c.push_back(
      {"CountOverflow",
       {{"bad.msh", replaced(base, "$Nodes\n5\n", "$Nodes\n123456789012345678901234567890\n")}},
       {"bad.msh:10: expected number of nodes (an integer), found '123456789012345678901234567890'"}});
  c.push_back({"Msh41NodeBlocksShort",
               {{"bad.msh", replaced(base41, "3 5 1 5", "3 6 1 5")}},
               {"bad.msh:32: the node blocks hold 5 nodes but the $Nodes header announces 6 (wrong count)"}});
  c.push_back({"Msh41NodeBlocksLong",
               {{"bad.msh", replaced(base41, "3 5 1 5", "3 4 1 5")}},
               {"bad.msh:30: node blocks hold more than the 4 nodes the $Nodes header announces"}});
  c.push_back({"Msh41ElementBlockCount",
               {{"bad.msh", replaced(base41, "3 4 10 21", "4 4 10 21")}},
               {"bad.msh:43: $Elements ends ('$EndElements') after 3 of the 4 element blocks announced"}});
  c.push_back(
      {"Msh41UnknownEntity",
       {{"bad.msh", replaced(base41, "3 1 4 2", "3 9 4 2")}},
       {"bad.msh:40: the element block refers to entity 9 of dimension 3, which is not in $Entities"}});
  c.push_back({"Msh41BlockDimension",
               {{"bad.msh", replaced(base41, "3 1 4 2", "2 1 4 2")}},
               {"bad.msh:40: element type 4 has dimension 3 but the block's entity has dimension 2"}});
  c.push_back({"Msh41ParametricMissing",
               {{"bad.msh", replaced(base41, "1 0 0 0.1 0.2", "1 0 0 0.1")}},
               {"bad.msh:27: expected 5 values (x, y, z and the parametric coordinates), found 4"}});
  c.push_back({"Msh41EntityTruncated",
               {{"bad.msh", replaced(base41, "1 0 0 0 1 1 0 1 5 0", "1 0 0 0 1 1 0 1 5")}},
               {"bad.msh:15: missing number of bounding entities"}});
  // Bad values.
  c.push_back({"NanCoordinate",
               {{"bad.msh", replaced(base, "3 0 1 0", "3 0 nan 0")}},
               {"bad.msh:13: node 3: the y coordinate is not finite ('nan')"}});
  c.push_back({"InfCoordinate",
               {{"bad.msh", replaced(base, "4 0 0 1", "4 0 0 -inf")}},
               {"bad.msh:14: node 4: the z coordinate is not finite ('-inf')"}});
  c.push_back({"OutOfRangeCoordinate",
               {{"bad.msh", replaced(base, "4 0 0 1", "4 0 0 1e999")}},
               {"bad.msh:14: node 4: expected the z coordinate (a number), found '1e999'"}});
  c.push_back({"GarbageCoordinate",
               {{"bad.msh", replaced(base, "3 0 1 0", "3 0 1.0abc 0")}},
               {"bad.msh:13: node 3: expected the y coordinate (a number), found '1.0abc'"}});
  c.push_back({"GarbageNodeTag",
               {{"bad.msh", replaced(base, "3 0 1 0", "x3 0 1 0")}},
               {"bad.msh:13: expected node tag (an integer), found 'x3'"}});
  c.push_back({"GarbageElementNode",
               {{"bad.msh", replaced(base, "1 2 3 4 5", "1 2 3 4 five")}},
               {"bad.msh:22: expected node tag (an integer), found 'five'"}});
  c.push_back({"BinaryGarbage",
               {{"bad.msh", replaced(base, "3 0 1 0", std::string("3 0 \x01\xff 0", 8))}},
               {"bad.msh:13: node 3: expected the y coordinate (a number), found '\\x01\\xff'"}});
  c.push_back({"ElementTooFewNodes",
               {{"bad.msh", replaced(base, "21 4 2 6 1 2 3 4 5", "21 4 2 6 1 2 3 4")}},
               {"bad.msh:22: expected 9 values (tag, type, 2 tags and 4 node tags), found 8"}});
  c.push_back({"SecondOrderTet",
               {{"bad.msh", replaced(base, "21 4 2 6 1 2 3 4 5", "21 11 2 6 1 2 3 4 5 1 2 3 4 5 1")}},
               {"bad.msh:22: unsupported element type 11 (only 4-node tetrahedra, type 4", "second-order"}});
  c.push_back(
      {"Hexahedron",
       {{"bad.msh", replaced(base, "21 4 2 6 1 2 3 4 5", "21 5 2 6 1 1 2 3 4 5 1 2 3")}},
       {"bad.msh:22: unsupported element type 5 (only 4-node tetrahedra, type 4", "8-node hexahedron"}});
  c.push_back({"Msh41UnsupportedType",
               {{"bad.msh", replaced(base41, "3 1 4 2", "3 1 11 2")}},
               {"bad.msh:40: unsupported element type 11 (only 4-node tetrahedra, type 4"}});
  // References and tags.
  c.push_back({"UnknownNodeTag",
               {{"bad.msh", replaced(base, "1 2 3 4 5", "1 2 3 4 9999")}},
               {"bad.msh:22: element 21 references node tag 9999, which is not in $Nodes"}});
  c.push_back({"DuplicateNodeTag",
               {{"bad.msh",
                 replaced(replaced(base, "$Nodes\n5\n", "$Nodes\n6\n"), "5 1 1 1\n", "5 1 1 1\n4 2 2 2\n")}},
               {"bad.msh:16: node 4: duplicate node tag 4; node 4 (line 14) has the same tag"}});
  c.push_back({"DuplicateElementTag",
               {{"bad.msh", replaced(base, "21 4 2 6 1 2 3 4 5", "20 4 2 6 1 2 3 4 5")}},
               {"bad.msh:22: element 20: duplicate element tag 20; element 20 (line 21) has the same tag"}});
  c.push_back({"DuplicatePointAndTetTag",
               {{"bad.msh", replaced(base, "10 15 2 7 1 1", "21 15 2 7 1 1")}},
               {"bad.msh:22: element 21: duplicate element tag 21; element 21 (line 19)"}});
  // Geometry and topology.
  c.push_back({"InvertedTet",
               {{"bad.msh", replaced(base, "1 2 3 4 5", "1 3 2 4 5")}},
               {"bad.msh:22: element 21 is inverted: signed volume -0.333 m^3 while 1 of the 2 tetrahedra"}});
  c.push_back({"DegenerateTet",
               {{"bad.msh", replaced(base, "5 1 1 1", "5 0.5 0.5 0")}},
               {"bad.msh:22: element 21 is degenerate (flat): volume ", "m^3, below the tolerance"}});
  c.push_back({"RepeatedNodeInTet",
               {{"bad.msh", replaced(base, "1 2 3 4 5", "1 2 3 4 4")}},
               {"bad.msh:22: element 21 is degenerate: it references node 4 (line 14) twice"}});
  c.push_back({"UnreferencedNode",
               {{"bad.msh",
                 replaced(replaced(base, "$Nodes\n5\n", "$Nodes\n6\n"), "5 1 1 1\n", "5 1 1 1\n77 2 2 2\n")}},
               {"bad.msh:16: node 77 is not referenced by any tetrahedron (unreferenced node)"}});
  c.push_back({"TrianglesOnly",
               {{"bad.msh", replaced(replaced(base, "$Elements\n4\n", "$Elements\n2\n"),
                                     "20 4 2 6 1 1 2 3 4\n21 4 2 6 1 2 3 4 5\n", "")}},
               {"bad.msh: no 4-node tetrahedra (element type 4) in $Elements", "add a Physical Volume"}});
  c.push_back({"NoElements", {{"bad.msh", msh22(kUnitNodes, {})}}, {"bad.msh: no 4-node tetrahedra"}});
  c.push_back(
      {"FaceSharedByThreeTets",
       {{"bad.msh",
         msh22({{1, 0, 0, 0}, {2, 1, 0, 0}, {3, 0, 1, 0}, {4, 0, 0, 1}, {5, 0, 0, -1}, {6, 0.2, 0.2, 2}},
               {{1, 1, 2, 3, 4}, {2, 1, 3, 2, 5}, {3, 1, 2, 3, 6}})}},
       {"bad.msh:15: element 1: non-manifold mesh: the face (node 1, node 2, node 3) is shared by 3 "
        "tetrahedra"}});
  c.push_back(
      {"TetsTouchingAlongAnEdge",
       {{"bad.msh",
         msh22({{1, 0, 0, 0}, {2, 1, 0, 0}, {3, 0, 1, 0}, {4, 0, 0, 1}, {5, 0, -1, 0}, {6, 0, 0, -1}},
               {{1, 1, 2, 3, 4}, {2, 1, 2, 5, 6}})}},
       {"bad.msh: non-manifold surface: the boundary edge between node 1 and node 2 is shared by 4 boundary "
        "triangles"}});
  c.push_back(
      {"TetsTouchingAtANode",
       {{"bad.msh", msh22({{1, 0, 0, 0},
                           {2, 1, 0, 0},
                           {3, 0, 1, 0},
                           {4, 0, 0, 1},
                           {5, -1, 0, 0},
                           {6, 0, -1, 0},
                           {7, 0, 0, -1}},
                          {{1, 1, 2, 3, 4}, {2, 1, 6, 5, 7}})}},
       {"bad.msh: non-manifold surface at boundary node 1 (line 6): its 6 boundary triangles form more than "
        "one fan"}});
  c.push_back(
      {"OverlappingTets",
       {{"bad.msh", msh22({{1, 0, 0, 0}, {2, 1, 0, 0}, {3, 0, 1, 0}, {4, 0, 0, 1}, {5, 0.2, 0.2, 0.5}},
                          {{1, 1, 2, 3, 4}, {2, 1, 2, 3, 5}})}},
       {"bad.msh:14: element 1 and element 2 (line 15) lie on the same side of their common face"}});
  c.push_back(
      {"DuplicateTet",
       {{"bad.msh", msh22(kUnitNodes, {{1, 1, 2, 3, 4}, {2, 2, 3, 1, 4}})}},
       {"bad.msh:14: element 2 has the same four nodes as element 1 (line 13) (duplicate tetrahedron)"}});
  // TetGen.
  c.push_back({"TetgenTruncatedNode",
               {{"cube.node", truncated_after_line(kNode, 5)}, {"cube.ele", kEle}},
               {"cube.node:5: end of file after 3 of the 4 points the header announces (truncated file?)"}});
  c.push_back({"TetgenMissingEle",
               {{"cube.node", kNode}},
               {"cube.ele: cannot open TetGen element file: no such file"}});
  c.push_back(
      {"TetgenMissingNode", {{"cube.ele", kEle}}, {"cube.node: cannot open TetGen node file: no such file"}});
  c.push_back({"TetgenTenNodeTets",
               {{"cube.node", kNode}, {"cube.ele", "1 10 0\n1 1 3 2 4 1 1 1 1 1 1\n"}},
               {"cube.ele:1: 10-node tetrahedra are not supported"}});
  c.push_back({"TetgenDimension2",
               {{"cube.node", replaced(kNode, "4 3 0 0", "4 2 0 0")}, {"cube.ele", kEle}},
               {"cube.node:1: dimension must be 3, found 2"}});
  c.push_back({"TetgenGarbageHeader",
               {{"cube.node", replaced(kNode, "4 3 0 0", "four 3 0 0")}, {"cube.ele", kEle}},
               {"cube.node:1: expected number of points (an integer), found 'four'"}});
  c.push_back({"TetgenUnknownPoint",
               {{"cube.node", kNode}, {"cube.ele", "1 4 0\n1 1 3 2 9\n"}},
               {"cube.ele:2: element 1 references point 9, which is not in cube.node"}});
  c.push_back({"TetgenNanCoordinate",
               {{"cube.node", replaced(kNode, "2 1 0 0", "2 NaN 0 0")}, {"cube.ele", kEle}},
               {"cube.node:4: x coordinate of point 2 is not finite ('NaN')"}});
  c.push_back({"TetgenExtraPoint",
               {{"cube.node", kNode + "5 1 1 1\n"}, {"cube.ele", kEle}},
               {"cube.node:7: unexpected data after the 4 points the header announces (wrong count?)"}});
  c.push_back({"TetgenExtraTet",
               {{"cube.node", kNode}, {"cube.ele", kEle + "2 1 2 3 4\n"}},
               {"cube.ele:3: unexpected data after the 1 tetrahedra the header announces"}});
  c.push_back({"TetgenDuplicatePoint",
               {{"cube.node", replaced(kNode, "4 0 0 1", "2 0 0 1")}, {"cube.ele", kEle}},
               {"cube.node:6: point 2: duplicate point index 2; point 2 (line 4) has the same index"}});
  c.push_back(
      {"TetgenAttributeCount",
       {{"cube.node", replaced(kNode, "4 3 0 0", "4 3 1 1")}, {"cube.ele", kEle}},
       {"cube.node:3: expected 6 values (index, x, y, z, 1 attributes, 1 boundary marker), found 4"}});
  c.push_back({"TetgenMixedOrientation",
               {{"cube.ele", "2 4 0\n7 1 3 2 4\n8 2 3 4 5\n"},
                {"cube.node", replaced(kNode, "4 3 0 0", "5 3 0 0") + "5 1 1 1\n"}},
               {"cube.ele:2: element 7 is inverted"}});
  c.push_back({"TetgenEmptyEle",
               {{"cube.node", kNode}, {"cube.ele", "# nothing\n\n"}},
               {"cube.ele: empty TetGen .ele file (no header line)"}});
  // Paths.
  c.push_back({"UnknownExtension",
               {{"mesh.vtk", "# vtk DataFile Version 3.0\n"}},
               {"mesh.vtk: unsupported mesh file type '.vtk' (expected .msh"}});
  return c;
}

class MeshMalformed : public ::testing::TestWithParam<Case> {};

TEST_P(MeshMalformed, ThrowsMeshErrorNamingFileLineAndProblem) {
  const Case& param = GetParam();
  TempDir dir;
  for (const auto& [name, content] : param.files) static_cast<void>(dir.write(name, content));
  const auto path = dir.path() / param.files.front().first;
  try {
    static_cast<void>(read_mesh(path));
    FAIL() << "expected core::InputError";
  } catch (const core::InputError& e) {
    for (const auto& needle : param.needles) EXPECT_THAT(e.what(), HasSubstr(needle));
  }
}

INSTANTIATE_TEST_SUITE_P(MeshFiles, MeshMalformed, ::testing::ValuesIn(make_cases()),
                         [](const ::testing::TestParamInfo<Case>& param_info) {
                           return param_info.param.name;
                         });

TEST(MeshMalformedPaths, MissingFile) {
  TempDir dir;
  const auto path = dir.path() / "absent.msh";
  EXPECT_THAT([&] { static_cast<void>(read_mesh(path)); },
              ::testing::ThrowsMessage<core::InputError>(
                  HasSubstr(path.string() + ": cannot open Gmsh mesh: no such file")));
}

TEST(MeshMalformedPaths, DirectoryInsteadOfFile) {
  TempDir dir;
  const auto path = dir.path() / "folder.msh";
  std::filesystem::create_directory(path);
  EXPECT_THAT([&] { static_cast<void>(read_mesh(path)); },
              ::testing::ThrowsMessage<core::InputError>(
                  HasSubstr(path.string() + ": cannot read Gmsh mesh: it is a directory")));
}

// Every mesh path is checked to be a regular file before it is opened: a
// FIFO must not block, a device must not be read without end.
TEST(MeshMalformedPaths, FifoDeviceAndLinkLoopAreNamed) {
  TempDir dir;
  const auto error = [](const std::filesystem::path& p) {
    return test_support::finishes_within(std::chrono::seconds(10), [p] {
      try {
        static_cast<void>(read_mesh(p));
      } catch (const core::InputError& e) {
        return std::string(e.what());
      }
      return std::string("read");
    });
  };
  const auto fifo = dir.path() / "pipe.msh";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_THAT(error(fifo), HasSubstr("pipe.msh: cannot read Gmsh mesh: it is a FIFO"));
  const auto zero = dir.path() / "zero.msh";
  std::filesystem::create_symlink("/dev/zero", zero);
  EXPECT_THAT(error(zero), HasSubstr("zero.msh: cannot read Gmsh mesh: it is a character device"));
  const auto urandom = dir.path() / "random.node";
  std::filesystem::create_symlink("/dev/urandom", urandom);
  static_cast<void>(dir.write("random.ele", "1 4 0\n1 1 2 3 4\n"));
  EXPECT_THAT(error(urandom),
              HasSubstr("random.node: cannot read TetGen node file: it is a character device"));
  const auto a = dir.path() / "a.msh";
  std::filesystem::create_symlink(dir.path() / "b.msh", a);
  std::filesystem::create_symlink(a, dir.path() / "b.msh");
  EXPECT_THAT(error(a), HasSubstr("a.msh: cannot open Gmsh mesh: too many levels of symbolic links"));
}

// A TetGen count that passes "count <= file size" in a sparse file must not
// ask for memory the file cannot fill: each point line is >= 8 bytes.
TEST(MeshMalformedPaths, TetgenCountBeyondWhatTheFileHoldsIsRefusedFromTheHeader) {
  TempDir dir;
  const auto node = dir.write("sparse.node", "10000000 3 0 0\n");
  std::filesystem::resize_file(node, 16u << 20);
  static_cast<void>(dir.write("sparse.ele", "1 4 0\n1 1 2 3 4\n"));
  EXPECT_THAT([&] { static_cast<void>(read_mesh(node)); },
              ::testing::ThrowsMessage<core::InputError>(
                  AllOf(HasSubstr("sparse.node:1: number of points is 10000000, more than the"),
                        HasSubstr("at least 8 bytes each"))));
}

TEST(MeshMalformedPaths, TetgenNeedsNodeOrEle) {
  EXPECT_THAT(
      [&] { static_cast<void>(read_tetgen("/tmp/x.face")); },
      ::testing::ThrowsMessage<core::InputError>(HasSubstr("expected a path ending in .node or .ele")));
}

// Every prefix of real files, and deterministic byte corruptions: each
// either loads or throws core::InputError; nothing else escapes, nothing crashes.
void expect_loads_or_mesh_error(const TempDir& dir, const std::string& name, const std::string& text,
                                int& errors, int& loads) {
  const auto path = dir.write(name, text);
  try {
    const TetMesh mesh = read_mesh(path);
    ++loads;
    EXPECT_GT(mesh.num_tets(), 0);
  } catch (const core::InputError& e) {
    ++errors;
    EXPECT_THAT(e.what(), HasSubstr(name));
  } catch (const std::exception& e) {
    ADD_FAILURE() << "unexpected exception type for " << text.size() << " bytes: " << e.what();
  }
}

TEST(MeshMalformedFuzz, EveryTruncationOfRealFilesThrowsMeshError) {
  TempDir dir;
  for (const char* fixture : {"sphere_msh41.msh", "sphere_msh22.msh"}) {
    const std::string text = testing::read_file(testing::data_path(fixture));
    ASSERT_GT(text.size(), 1000U);
    int errors = 0;
    int loads = 0;
    // (Cutting only the final newline leaves a complete file.)
    for (std::size_t cut = 0; cut + 1 < text.size(); cut += 89) {
      expect_loads_or_mesh_error(dir, "cut.msh", text.substr(0, cut), errors, loads);
    }
    EXPECT_EQ(loads, 0) << fixture;
    EXPECT_GT(errors, 200) << fixture;
  }
  const std::string hand = testing::kTwoTetsMsh41;
  int errors = 0;
  int loads = 0;
  for (std::size_t cut = 0; cut + 1 < hand.size(); ++cut) {
    expect_loads_or_mesh_error(dir, "cut.msh", hand.substr(0, cut), errors, loads);
  }
  // Complete: cut just after "$EndElements" and after its newline (the
  // optional $NodeData section then is absent); a cut inside $NodeData
  // leaves that section unterminated.
  EXPECT_EQ(loads, 2);
}

TEST(MeshMalformedFuzz, ByteCorruptionsNeverEscapeAsOtherErrors) {
  TempDir dir;
  const std::string text = testing::read_file(testing::data_path("sphere_msh41.msh"));
  std::uint64_t state = 0x9e3779b97f4a7c15ULL;
  const auto next = [&state] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return state >> 33;
  };
  constexpr std::array<char, 12> kBytes{'0', '9', '-', '.', 'e', ' ', '\n', '$', 'x', '\0', '\x7f', '"'};
  int errors = 0;
  int loads = 0;
  for (int round = 0; round < 300; ++round) {
    std::string corrupt = text;
    const int flips = 1 + static_cast<int>(next() % 3);
    for (int k = 0; k < flips; ++k) {
      corrupt[next() % corrupt.size()] = kBytes[next() % kBytes.size()];
    }
    expect_loads_or_mesh_error(dir, "corrupt.msh", corrupt, errors, loads);
  }
  EXPECT_EQ(errors + loads, 300);
  EXPECT_GT(errors, 100);  // most corruptions are detected
}

}  // namespace
}  // namespace softgrasp::fem
