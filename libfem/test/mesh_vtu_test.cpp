// VTU output.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "mesh_test_support.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/mesh_io.hpp"

namespace softgrasp::fem {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

struct Array {
  std::string type;
  int components = 1;
  std::vector<std::string> values;
};

struct Vtu {
  long points = -1;
  long cells = -1;
  std::map<std::string, Array> arrays;  // by Name; the Points array as "Points"
};

// A small reader for what write_vtu produces: attributes by regex, values
// as whitespace-separated tokens between the DataArray tags.
Vtu parse_vtu(const std::string& text) {
  Vtu vtu;
  std::smatch m;
  if (std::regex_search(text, m, std::regex(R"re(<Piece NumberOfPoints="(\d+)" NumberOfCells="(\d+)">)re"))) {
    vtu.points = std::stol(m[1]);
    vtu.cells = std::stol(m[2]);
  }
  // (std::regex only on the short attribute strings: libstdc++'s regex
  // recurses per character and would overflow the stack on long bodies.)
  std::size_t at = 0;
  while ((at = text.find("<DataArray ", at)) != std::string::npos) {
    const std::size_t close = text.find('>', at);
    const std::size_t end = text.find("</DataArray>", close);
    EXPECT_NE(end, std::string::npos);
    if (close == std::string::npos || end == std::string::npos) break;
    const std::string attributes = text.substr(at + 11, close - at - 11);
    Array a;
    std::smatch am;
    if (std::regex_search(attributes, am, std::regex(R"re(type="(\w+)")re"))) a.type = am[1];
    if (std::regex_search(attributes, am, std::regex(R"re(NumberOfComponents="(\d+)")re")))
      a.components = std::stoi(am[1]);
    std::string name = "Points";
    if (std::regex_search(attributes, am, std::regex(R"re(Name="(\w+)")re"))) name = am[1];
    std::istringstream values(text.substr(close + 1, end - close - 1));
    for (std::string v; values >> v;) a.values.push_back(v);
    vtu.arrays[name] = a;
    at = end;
  }
  return vtu;
}

double to_double(const std::string& s) {
  double v = 0;
  std::from_chars(s.data(), s.data() + s.size(), v);
  return v;
}

TEST(Vtu, WritesCountsTagsDisplacementAndStress) {
  TetMesh mesh = testing::kuhn_cube(2, 0.1);
  for (Index i = 0; i < mesh.num_nodes(); ++i) mesh.node_tags.push_back(100 + i);
  validate_mesh(mesh);
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Random(3, mesh.num_nodes()) * 1e-3;
  std::vector<double> von_mises(static_cast<std::size_t>(mesh.num_tets()));
  for (std::size_t t = 0; t < von_mises.size(); ++t) von_mises[t] = 1000.0 / 3.0 * static_cast<double>(t);

  TempDir dir;
  const auto path = dir.path() / "out.vtu";
  write_vtu(path, mesh, &u, von_mises);
  const std::string text = testing::read_file(path);
  EXPECT_THAT(text, HasSubstr(R"(<VTKFile type="UnstructuredGrid")"));
  const Vtu vtu = parse_vtu(text);
  EXPECT_EQ(vtu.points, 27);
  EXPECT_EQ(vtu.cells, 48);
  ASSERT_TRUE(vtu.arrays.contains("Points"));
  EXPECT_EQ(vtu.arrays.at("Points").values.size(), 27U * 3U);
  EXPECT_EQ(vtu.arrays.at("Points").type, "Float64");
  ASSERT_TRUE(vtu.arrays.contains("node_tag"));
  EXPECT_EQ(vtu.arrays.at("node_tag").type, "Int64");
  EXPECT_EQ(vtu.arrays.at("node_tag").values.front(), "100");
  EXPECT_EQ(vtu.arrays.at("node_tag").values.back(), "126");
  ASSERT_TRUE(vtu.arrays.contains("displacement"));
  const Array& d = vtu.arrays.at("displacement");
  EXPECT_EQ(d.type, "Float64");
  EXPECT_EQ(d.components, 3);
  ASSERT_EQ(d.values.size(), 27U * 3U);
  for (Eigen::Index i = 0; i < u.cols(); ++i) {
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(to_double(d.values[static_cast<std::size_t>(3 * i + k)]), u(k, i));  // exact round trip
  }
  ASSERT_TRUE(vtu.arrays.contains("von_mises"));
  ASSERT_EQ(vtu.arrays.at("von_mises").values.size(), 48U);
  EXPECT_EQ(to_double(vtu.arrays.at("von_mises").values[7]), von_mises[7]);
  ASSERT_TRUE(vtu.arrays.contains("connectivity"));
  const auto& conn = vtu.arrays.at("connectivity").values;
  ASSERT_EQ(conn.size(), 48U * 4U);
  EXPECT_EQ(conn[4 * 5 + 2], std::to_string(mesh.tets[5][2]));
  const auto& offsets = vtu.arrays.at("offsets").values;
  ASSERT_EQ(offsets.size(), 48U);
  EXPECT_EQ(offsets.front(), "4");
  EXPECT_EQ(offsets.back(), "192");
  const auto& types = vtu.arrays.at("types").values;
  ASSERT_EQ(types.size(), 48U);
  EXPECT_TRUE(std::all_of(types.begin(), types.end(), [](const std::string& t) { return t == "10"; }));
  EXPECT_EQ(vtu.arrays.at("element_tag").values.back(), "48");
}

TEST(Vtu, OptionalArraysAreOmitted) {
  TetMesh mesh = testing::kuhn_cube(1);
  validate_mesh(mesh);
  TempDir dir;
  const auto path = dir.path() / "rest.vtu";
  write_vtu(path, mesh);
  const Vtu vtu = parse_vtu(testing::read_file(path));
  EXPECT_EQ(vtu.points, 8);
  EXPECT_EQ(vtu.cells, 6);
  EXPECT_FALSE(vtu.arrays.contains("displacement"));
  EXPECT_FALSE(vtu.arrays.contains("von_mises"));
  EXPECT_TRUE(vtu.arrays.contains("node_tag"));
}

TEST(Vtu, ReplacesAnExistingFileAndLeavesNoTemporaries) {
  TetMesh mesh = testing::kuhn_cube(1);
  validate_mesh(mesh);
  TempDir dir;
  const auto path = dir.write("out.vtu", "old contents");
  write_vtu(path, mesh);
  EXPECT_EQ(parse_vtu(testing::read_file(path)).cells, 6);
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1);
}

TEST(Vtu, UnwritablePathIsAnErrorNamingItAndWritesNothing) {
  TetMesh mesh = testing::kuhn_cube(1);
  validate_mesh(mesh);
  TempDir dir;
  const auto missing = dir.path() / "no" / "such" / "dir" / "out.vtu";
  EXPECT_THAT(
      [&] { write_vtu(missing, mesh); },
      ::testing::ThrowsMessage<core::InputError>(HasSubstr(missing.string() + ": cannot write VTU file")));
  // Renaming onto a directory fails after the temporary was written: the
  // directory stays and the temporary is removed.
  const auto directory = dir.path() / "taken.vtu";
  std::filesystem::create_directory(directory);
  EXPECT_THAT(
      [&] { write_vtu(directory, mesh); },
      ::testing::ThrowsMessage<core::InputError>(HasSubstr(directory.string() + ": cannot write VTU file")));
  EXPECT_TRUE(std::filesystem::is_directory(directory));
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1);  // just taken.vtu/
}

}  // namespace
}  // namespace softgrasp::fem
