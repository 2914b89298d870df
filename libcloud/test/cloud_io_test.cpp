// Point-cloud readers and writers: round trips of every format and encoding,
// skipped properties, the NaN policy, and one test per malformed input.

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>

#include "softgrasp/cloud/key_points.hpp"
#include "softgrasp/cloud/point_cloud_io.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/test_support/liver_fixtures.hpp"

namespace softgrasp::cloud {
namespace {

using ::testing::HasSubstr;

Eigen::Matrix3Xd random_points(int n, std::uint64_t seed) {
  SplitMix64 rng(seed);
  Eigen::Matrix3Xd p(3, n);
  for (int i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) p(a, i) = 0.2 * (rng.uniform() - 0.5);
  }
  return p;
}

// Runs `f` and returns the core::InputError message ("" if it did not throw).
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

std::string error_of_parse(std::string_view bytes, CloudFormat format) {
  return error_of([&] { (void)parse_point_cloud(bytes, format, "t.cloud"); });
}

template <typename T>
void append(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(b, sizeof(T));
}

struct RoundTripCase {
  CloudFormat format;
  bool binary;
  bool double_precision;
};

class CloudIoRoundTrip : public ::testing::TestWithParam<RoundTripCase> {};

TEST_P(CloudIoRoundTrip, EncodeParse) {
  const RoundTripCase c = GetParam();
  const Eigen::Matrix3Xd p = random_points(257, 11);
  CloudWriteOptions o;
  o.format = c.format;
  o.binary = c.binary;
  o.double_precision = c.double_precision;
  o.comment = "round trip\nsecond line";
  const std::string bytes = encode_point_cloud(p, o);
  const PointCloud back = parse_point_cloud(bytes, c.format, "mem");
  ASSERT_EQ(back.size(), p.cols());
  EXPECT_EQ(back.dropped_points, 0U);
  if (c.double_precision) {
    EXPECT_EQ((back.points - p).cwiseAbs().maxCoeff(), 0.0);  // shortest round-trip text / raw bytes
  } else if (c.format != CloudFormat::kXyz) {
    // A float property reads back as exactly the float written.
    EXPECT_EQ((back.points - p.cast<float>().cast<double>()).cwiseAbs().maxCoeff(), 0.0);
  } else {
    // XYZ has no types: the float's shortest text read as a double.
    EXPECT_LT((back.points - p).cwiseAbs().maxCoeff(), 1e-7 * 0.1);
  }
}

TEST_P(CloudIoRoundTrip, WriteRead) {
  const RoundTripCase c = GetParam();
  const Eigen::Matrix3Xd p = random_points(50, 12);
  const char* ext = c.format == CloudFormat::kPly ? "ply" : c.format == CloudFormat::kPcd ? "pcd" : "xyz";
  const auto path = test_support::test_dir() / (std::string("cloud.") + ext);
  write_point_cloud(path, p, {c.format, c.binary, true, ""});
  const PointCloud back = read_point_cloud(path);
  EXPECT_EQ(back.source, path.string());
  ASSERT_EQ(back.size(), 50);
  EXPECT_EQ((back.points - p).cwiseAbs().maxCoeff(), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Formats, CloudIoRoundTrip,
                         ::testing::Values(RoundTripCase{CloudFormat::kPly, false, false},
                                           RoundTripCase{CloudFormat::kPly, false, true},
                                           RoundTripCase{CloudFormat::kPly, true, false},
                                           RoundTripCase{CloudFormat::kPly, true, true},
                                           RoundTripCase{CloudFormat::kPcd, false, false},
                                           RoundTripCase{CloudFormat::kPcd, false, true},
                                           RoundTripCase{CloudFormat::kPcd, true, false},
                                           RoundTripCase{CloudFormat::kPcd, true, true},
                                           RoundTripCase{CloudFormat::kXyz, false, false},
                                           RoundTripCase{CloudFormat::kXyz, false, true}));

TEST(CloudIoPly, AsciiSkipsOtherPropertiesAndElements) {
  const std::string text =
      "ply\r\nformat ascii 1.0\r\ncomment made by hand\r\nobj_info none\r\n"
      "element camera 1\r\nproperty float fx\r\nproperty list uchar int ids\r\n"
      "element vertex 2\r\nproperty uchar red\r\nproperty float x\r\nproperty list uchar float extra\r\n"
      "property double y\r\nproperty float z\r\nproperty float nx\r\n"
      "element face 1\r\nproperty list uchar int vertex_indices\r\nend_header\r\n"
      "500 3 1 2 3\r\n"
      "255 1.5 2 9 9 -2.5 3.25 0.1\r\n"
      "\r\n"
      "0 4 0 5 6 0\r\n"
      "3 0 1 1\r\n";
  const PointCloud c = parse_point_cloud(text, CloudFormat::kPly, "a.ply");
  ASSERT_EQ(c.size(), 2);
  EXPECT_EQ(c.points.col(0), Eigen::Vector3d(1.5, -2.5, 3.25));
  EXPECT_EQ(c.points.col(1), Eigen::Vector3d(4, 5, 6));
}

TEST(CloudIoPly, BinarySkipsListsAndOtherElements) {
  std::string b =
      "ply\nformat binary_little_endian 1.0\n"
      "element edge 1\nproperty list uchar int vertex_indices\nproperty short w\n"
      "element vertex 2\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
      "property list ushort double samples\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  append<std::uint8_t>(b, 2);
  append<std::int32_t>(b, 0);
  append<std::int32_t>(b, 1);
  append<std::int16_t>(b, 7);
  for (int v = 0; v < 2; ++v) {
    append<float>(b, 1.0F + static_cast<float>(v));
    append<float>(b, 2.0F);
    append<float>(b, -3.0F);
    append<std::uint8_t>(b, 200);
    append<std::uint16_t>(b, static_cast<std::uint16_t>(v + 1));
    for (int k = 0; k <= v; ++k) append<double>(b, 0.5);
  }
  append<std::uint8_t>(b, 3);  // the face: walked to the end of the data, not kept
  for (std::int32_t k = 0; k < 3; ++k) append<std::int32_t>(b, k);
  const PointCloud c = parse_point_cloud(b, CloudFormat::kPly, "b.ply");
  ASSERT_EQ(c.size(), 2);
  EXPECT_EQ(c.points.col(0), Eigen::Vector3d(1, 2, -3));
  EXPECT_EQ(c.points.col(1), Eigen::Vector3d(2, 2, -3));
}

TEST(CloudIoPcd, SkipsOtherFieldsAsciiAndBinary) {
  const std::string header =
      "# .PCD v0.7\nVERSION .7\nFIELDS rgb x y z normal count\nSIZE 4 8 8 4 4 2\nTYPE U F F F F I\n"
      "COUNT 1 1 1 1 3 2\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\n";
  const std::string ascii = header + "DATA ascii\n7 1 2 3 0 0 1 4 5\n\n8 -1 -2 -3.5 0 1 0 6 7\n";
  const PointCloud a = parse_point_cloud(ascii, CloudFormat::kPcd, "a.pcd");
  ASSERT_EQ(a.size(), 2);
  EXPECT_EQ(a.points.col(1), Eigen::Vector3d(-1, -2, -3.5));
  std::string bin = header + "DATA binary\n";
  for (int v = 0; v < 2; ++v) {
    append<std::uint32_t>(bin, 0xFFFFFFU);
    append<double>(bin, 1.0 + v);
    append<double>(bin, 2.0);
    append<float>(bin, -3.0F);
    for (int k = 0; k < 3; ++k) append<float>(bin, 0.0F);
    append<std::int16_t>(bin, 1);
    append<std::int16_t>(bin, 2);
  }
  const PointCloud b = parse_point_cloud(bin, CloudFormat::kPcd, "b.pcd");
  ASSERT_EQ(b.size(), 2);
  EXPECT_EQ(b.points.col(1), Eigen::Vector3d(2, 2, -3));
}

TEST(CloudIoXyz, CommasCommentsAndExtraColumns) {
  const std::string text =
      "# x y z nx ny nz\n\n1,2,3\n  4 5 6 0 0 1  # a normal\n7, 8 ,9,255,0,0\n+1e-3\t-2E-3 3\n";
  const PointCloud c = parse_point_cloud(text, CloudFormat::kXyz, "c.xyz");
  ASSERT_EQ(c.size(), 4);
  EXPECT_EQ(c.points.col(2), Eigen::Vector3d(7, 8, 9));
  EXPECT_EQ(c.points.col(3), Eigen::Vector3d(1e-3, -2e-3, 3));
}

TEST(CloudIoNonFinite, ErrorNamesTheLineOrPoint) {
  EXPECT_THAT(error_of_parse("1 2 3\n4 nan 6\n", CloudFormat::kXyz),
              AllOf(HasSubstr("t.cloud:2: "), HasSubstr("non-finite")));
  std::string b =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n";
  for (float v : {1.0F, 2.0F, 3.0F, std::numeric_limits<float>::infinity(), 0.0F, 0.0F}) append<float>(b, v);
  EXPECT_THAT(error_of_parse(b, CloudFormat::kPly), AllOf(HasSubstr("vertex 1"), HasSubstr("non-finite")));
}

TEST(CloudIoNonFinite, DropPolicyCountsDroppedPoints) {
  const std::string pcd =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3\nHEIGHT 1\nDATA ascii\n"
      "nan nan nan\n1 2 3\n4 5 inf\n";
  const PointCloud c = parse_point_cloud(pcd, CloudFormat::kPcd, "organized.pcd", {NonFinitePolicy::kDrop});
  ASSERT_EQ(c.size(), 1);
  EXPECT_EQ(c.dropped_points, 2U);
  EXPECT_EQ(c.points.col(0), Eigen::Vector3d(1, 2, 3));
}

TEST(CloudIoEmpty, EmptyFileGivesEmptyCloudThatCheckCloudRejects) {
  for (CloudFormat f : {CloudFormat::kPly, CloudFormat::kPcd, CloudFormat::kXyz}) {
    const PointCloud c = parse_point_cloud("", f, "empty.cloud");
    EXPECT_TRUE(c.empty());
    EXPECT_THAT(error_of([&] { check_cloud(c); }), AllOf(HasSubstr("empty.cloud"), HasSubstr("empty")));
  }
  const PointCloud only_comments = parse_point_cloud("# nothing\n\n", CloudFormat::kXyz, "c.xyz");
  EXPECT_TRUE(only_comments.empty());
}

struct Malformed {
  const char* name;
  CloudFormat format;
  std::string bytes;
  std::vector<std::string> expected;  // substrings of the message
};

class CloudIoMalformed : public ::testing::TestWithParam<Malformed> {};

TEST_P(CloudIoMalformed, GivesItsError) {
  const Malformed& m = GetParam();
  const std::string msg = error_of_parse(m.bytes, m.format);
  ASSERT_FALSE(msg.empty()) << m.name << ": no core::InputError";
  EXPECT_THAT(msg, HasSubstr("t.cloud"));
  for (const std::string& e : m.expected) EXPECT_THAT(msg, HasSubstr(e)) << m.name;
}

const std::string kPlyHead = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n";

INSTANTIATE_TEST_SUITE_P(
    Inputs, CloudIoMalformed,
    ::testing::Values(
        Malformed{"PlyMagic", CloudFormat::kPly, "plx\nformat ascii 1.0\n", {"t.cloud:1:", "not a PLY"}},
        Malformed{"PlyNoFormat",
                  CloudFormat::kPly,
                  "ply\nelement vertex 0\nproperty float x\nend_header\n",
                  {"no 'format'"}},
        Malformed{"PlyBigEndian",
                  CloudFormat::kPly,
                  "ply\nformat binary_big_endian 1.0\n",
                  {"t.cloud:2:", "binary_big_endian"}},
        Malformed{"PlyNoEndHeader", CloudFormat::kPly, kPlyHead, {"end_header"}},
        Malformed{"PlyNoVertex",
                  CloudFormat::kPly,
                  "ply\nformat ascii 1.0\nelement face 0\nend_header\n",
                  {"no 'element vertex'"}},
        Malformed{"PlyMissingZ", CloudFormat::kPly, kPlyHead + "end_header\n1 2\n3 4\n", {"no property 'z'"}},
        Malformed{
            "PlyIntX",
            CloudFormat::kPly,
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty int x\nproperty float y\nproperty float z\n"
            "end_header\n1 2 3\n",
            {"'x' must be a float or double"}},
        Malformed{"PlyUnknownKeyword",
                  CloudFormat::kPly,
                  "ply\nformat ascii 1.0\nelemnt vertex 1\n",
                  {"t.cloud:3:", "elemnt"}},
        Malformed{"PlyUnknownType",
                  CloudFormat::kPly,
                  "ply\nformat ascii 1.0\nelement vertex 1\nproperty real x\n",
                  {"t.cloud:4:", "real"}},
        Malformed{"PlyAsciiTruncated",
                  CloudFormat::kPly,
                  kPlyHead + "property float z\nend_header\n1 2 3\n",
                  {"ends after 1 of 2"}},
        Malformed{"PlyAsciiNotANumber",
                  CloudFormat::kPly,
                  kPlyHead + "property float z\nend_header\n1 2 3\n1 b 3\n",
                  {"t.cloud:9:", "'y'", "'b'"}},
        Malformed{"PlyAsciiColumnCount",
                  CloudFormat::kPly,
                  kPlyHead + "property float z\nend_header\n1 2 3 4\n",
                  {"t.cloud:8:", "4 values"}},
        Malformed{
            "PlyBinaryTruncated",
            CloudFormat::kPly,
            "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty double x\nproperty double y\n"
            "property double z\nend_header\n0123456789abcdef01234567",
            {"truncated", "vertex 1 of 2"}},
        Malformed{"PcdCompressed",
                  CloudFormat::kPcd,
                  "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA binary_compressed\n",
                  {"t.cloud:6:", "binary_compressed", "pcl_convert_pcd_ascii_binary"}},
        Malformed{"PcdNoVersion",
                  CloudFormat::kPcd,
                  "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n",
                  {"VERSION"}},
        Malformed{"PcdBadVersion", CloudFormat::kPcd, "VERSION 0.5\n", {"t.cloud:1:", "0.5"}},
        Malformed{"PcdNoZ",
                  CloudFormat::kPcd,
                  "VERSION 0.7\nFIELDS x y rgb\nSIZE 4 4 4\nTYPE F F U\nWIDTH 1\nDATA ascii\n1 2 3\n",
                  {"t.cloud:2:", "no 'z'"}},
        Malformed{"PcdSizeCount",
                  CloudFormat::kPcd,
                  "VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n",
                  {"SIZE has 2"}},
        Malformed{"PcdIntegerX",
                  CloudFormat::kPcd,
                  "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE U F F\nWIDTH 1\nDATA ascii\n1 2 3\n",
                  {"field 'x' must be TYPE F"}},
        Malformed{
            "PcdPoints",
            CloudFormat::kPcd,
            "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 2\nPOINTS 3\nDATA ascii\n",
            {"POINTS 3", "2 × 2"}},
        Malformed{"PcdAsciiTooFew",
                  CloudFormat::kPcd,
                  "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nDATA ascii\n1 2 3\n",
                  {"1 point lines", "POINTS declares 2"}},
        Malformed{"PcdAsciiNotANumber",
                  CloudFormat::kPcd,
                  "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 zz\n",
                  {"t.cloud:7:", "'z'", "zz"}},
        Malformed{"PcdAsciiColumns",
                  CloudFormat::kPcd,
                  "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2\n",
                  {"t.cloud:7:", "2 values"}},
        Malformed{"PcdBinaryTruncated",
                  CloudFormat::kPcd,
                  "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nDATA binary\n0123456789ab",
                  {"12 bytes for 2 points", "truncated"}},
        Malformed{
            "PcdUnknownKey", CloudFormat::kPcd, "VERSION 0.7\nFEILDS x y z\n", {"t.cloud:2:", "FEILDS"}},
        Malformed{"XyzTwoNumbers", CloudFormat::kXyz, "1 2 3\n4 5\n", {"t.cloud:2:", "at least 3 numbers"}},
        Malformed{
            "XyzNotANumber", CloudFormat::kXyz, "1 2 3\n4 five 6\n", {"t.cloud:2:", "column 2 (y)", "five"}},
        Malformed{"XyzHeader",
                  CloudFormat::kXyz,
                  "x y z\n1 2 3\n",
                  {"t.cloud:1:", "header line must start with '#'"}},
        Malformed{"XyzEmptyField", CloudFormat::kXyz, "1,,3\n", {"t.cloud:1:", "column 2"}}),
    [](const ::testing::TestParamInfo<Malformed>& p) { return std::string(p.param.name); });

// A binary PCD header with the given FIELDS/SIZE/TYPE/COUNT and WIDTH, then
// `data` bytes of zeros.
std::string pcd_binary(std::string_view fields, std::string_view size, std::string_view type,
                       std::string_view count, std::string_view width, std::size_t data) {
  return fmt::format("VERSION 0.7\nFIELDS {}\nSIZE {}\nTYPE {}\nCOUNT {}\nWIDTH {}\nHEIGHT 1\nDATA binary\n",
                     fields, size, type, count, width) +
         std::string(data, '\0');
}

TEST(CloudIoPcd, HeaderArithmeticNeverWrapsAround) {
  // SIZE × COUNT summed over the fields would wrap to 10 bytes per point.
  EXPECT_THAT(error_of_parse(pcd_binary("a x y z b", "1 4 4 4 1", "U F F F U",
                                        "9223372036854775807 1 1 1 9223372036854775807", "2", 40),
                             CloudFormat::kPcd),
              AllOf(HasSubstr("t.cloud:5: COUNT"), HasSubstr("field 'a'")));
  // ... to 4 bytes: every point would be read 8 bytes past its end.
  EXPECT_THAT(
      error_of_parse(pcd_binary("x y z pad", "4 4 4 4", "F F F F", "1 1 1 4611686018427387902", "2", 64),
                     CloudFormat::kPcd),
      AllOf(HasSubstr("t.cloud:5: COUNT"), HasSubstr("field 'pad'")));
  // ... to 0: the size check would be skipped and 200 million points read.
  EXPECT_THAT(
      error_of_parse(pcd_binary("x y z pad", "4 4 4 4", "F F F F", "1 1 1 4611686018427387901", "40", 64),
                     CloudFormat::kPcd),
      HasSubstr("t.cloud:5: COUNT"));
  // The same in an ascii file (COUNT values per point on each line).
  EXPECT_THAT(error_of_parse("VERSION 0.7\nFIELDS x y z n\nSIZE 4 4 4 4\nTYPE F F F F\n"
                             "COUNT 1 1 1 18446744073709551613\nWIDTH 1\nDATA ascii\n1 2 3\n",
                             CloudFormat::kPcd),
              HasSubstr("t.cloud:5: COUNT"));
  // WIDTH × HEIGHT that wraps to 0.
  EXPECT_THAT(error_of_parse("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 4294967296\n"
                             "HEIGHT 4294967296\nDATA binary\n" +
                                 std::string(64, '\0'),
                             CloudFormat::kPcd),
              AllOf(HasSubstr("t.cloud"), HasSubstr("WIDTH")));
}

TEST(CloudIoPcd, PointsAreBoundedByTheBytesOfData) {
  // 10^12 points, binary and ascii: refused from the header, before anything is reserved.
  EXPECT_THAT(error_of_parse("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1000000000000\n"
                             "POINTS 1000000000000\nDATA binary\n" +
                                 std::string(1 << 16, '\0'),
                             CloudFormat::kPcd),
              AllOf(HasSubstr("t.cloud"), HasSubstr("1000000000000")));
  EXPECT_THAT(
      error_of_parse(pcd_binary("x y z", "4 4 4", "F F F", "1 1 1", "10000", 1 << 16), CloudFormat::kPcd),
      HasSubstr("65536 bytes for 10000 points of 12 bytes each (120000 needed; truncated?)"));
  // Ascii: what is reserved is bounded by the bytes of data, and the body is read as far as it goes.
  EXPECT_THAT(error_of_parse("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 10000\nDATA ascii\n" +
                                 std::string(1 << 16, '1'),
                             CloudFormat::kPcd),
              HasSubstr("t.cloud:7: 1 values, FIELDS/COUNT declare 3"));
}

TEST(CloudIoPcd, DataAfterTheDeclaredPointsIsAnError) {
  EXPECT_THAT(error_of_parse(pcd_binary("x y z", "4 4 4", "F F F", "1 1 1", "2", 25), CloudFormat::kPcd),
              AllOf(HasSubstr("t.cloud: binary data"), HasSubstr("1 byte(s) after the 2 points")));
}

// An ascii PLY of `vertices` declared vertices followed by `lines` point lines.
std::string ply_ascii(int vertices, int lines) {
  std::string s = fmt::format(
      "ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\n"
      "end_header\n",
      vertices);
  for (int i = 0; i < lines; ++i) s += fmt::format("{} 0.5 0.25\n", i);
  return s;
}

TEST(CloudIoPly, DataAfterTheDeclaredElementsIsAnError) {
  EXPECT_EQ(parse_point_cloud(ply_ascii(309, 309), CloudFormat::kPly, "t.ply").size(), 309);
  // 309 declared, 409 given: line 8 + 309 is the first one too many.
  EXPECT_THAT(
      error_of_parse(ply_ascii(309, 409), CloudFormat::kPly),
      AllOf(HasSubstr("t.cloud:317: "), HasSubstr("after the 309 'vertex' items the header declares")));
  // Elements after the vertices are walked to the end of the data too.
  std::string faces = ply_ascii(3, 3);
  faces.replace(faces.find("end_header"), 10,
                "element face 1\nproperty list uchar int vertex_indices\nend_header");
  EXPECT_EQ(parse_point_cloud(faces + "3 0 1 2\n", CloudFormat::kPly, "t.ply").size(), 3);
  EXPECT_THAT(error_of_parse(faces, CloudFormat::kPly), HasSubstr("ends after 0 of 1 'face' lines"));
  EXPECT_THAT(error_of_parse(faces + "3 0 1 2\n3 0 1 2\n", CloudFormat::kPly),
              AllOf(HasSubstr("t.cloud:14: "), HasSubstr("after the 1 'face' items")));
  // Binary: bytes after the last element.
  std::string b =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n";
  for (float v : {1.0F, 2.0F, 3.0F}) append<float>(b, v);
  EXPECT_EQ(parse_point_cloud(b, CloudFormat::kPly, "t.ply").size(), 1);
  EXPECT_THAT(error_of_parse(b + "junk", CloudFormat::kPly),
              AllOf(HasSubstr("t.cloud: binary data"), HasSubstr("4 byte(s) after the last element")));
}

TEST(CloudIoPly, ElementCountsAreBoundedByTheBytesOfData) {
  const std::string head =
      "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n";
  // 10^12 vertices, and 10^5 of 12 bytes in 64 kB: refused before anything is reserved.
  EXPECT_THAT(error_of_parse(fmt::format(fmt::runtime(head), 1000000000000LL) + std::string(1 << 16, '\0'),
                             CloudFormat::kPly),
              AllOf(HasSubstr("t.cloud:3: "), HasSubstr("'vertex'")));
  EXPECT_THAT(
      error_of_parse(fmt::format(fmt::runtime(head), 10000) + std::string(1 << 16, '\0'), CloudFormat::kPly),
      AllOf(HasSubstr("t.cloud: binary data"), HasSubstr("ends inside vertex 5461 of 10000")));
  // Each list item takes at least its count's bytes: 2^40 faces do not fit either.
  EXPECT_THAT(error_of_parse("ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\n"
                             "property float y\nproperty float z\nelement face 1099511627776\n"
                             "property list uchar int vertex_indices\nend_header\n" +
                                 std::string(1 << 16, '\0'),
                             CloudFormat::kPly),
              AllOf(HasSubstr("t.cloud:7: "), HasSubstr("'face'")));
}

TEST(CloudIoMessages, RawBytesOfTheFileAreEscaped) {
  const std::string ply =
      "ply\nformat ascii 1.0\nelement \x1b[31mvertex\xff 99999999\nproperty float x\nend_header\n";
  const std::string msg = error_of_parse(ply, CloudFormat::kPly);
  EXPECT_THAT(msg, HasSubstr("\\x1b[31mvertex\\xff"));
  EXPECT_EQ(msg.find('\x1b'), std::string::npos);
  const std::string pcd =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 \x07\xfe\n";
  EXPECT_EQ(error_of_parse(pcd, CloudFormat::kPcd).find('\x07'), std::string::npos);
  const std::string pcd_field =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 zz\n";
  EXPECT_THAT(error_of_parse(pcd_field, CloudFormat::kPcd), HasSubstr("field 'z'"));
  const std::string ply_prop =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
      "property list uchar float \x01q\nend_header\n1 2 3 x\n";
  const std::string prop_msg = error_of_parse(ply_prop, CloudFormat::kPly);
  EXPECT_THAT(prop_msg, HasSubstr("'\\x01q'"));
  EXPECT_EQ(prop_msg.find('\x01'), std::string::npos);
}

TEST(CloudIoFiles, FifoAndDevicesAreRefusedWithoutBlocking) {
  const auto dir = test_support::test_dir();
  const auto fifo = dir / "pipe.ply";
  std::filesystem::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto read = [](auto f) {
    return test_support::finishes_within(std::chrono::seconds(10), [f] { return error_of(f); });
  };
  EXPECT_THAT(read([&] { (void)read_point_cloud(fifo); }),
              HasSubstr("pipe.ply: cannot read point-cloud file: it is a FIFO"));
  const auto zero = dir / "zero.pcd";
  std::filesystem::remove(zero);
  std::filesystem::create_symlink("/dev/zero", zero);
  EXPECT_THAT(read([&] { (void)read_point_cloud(zero); }),
              HasSubstr("zero.pcd: cannot read point-cloud file: it is a character device"));
  const auto csv = dir / "pipe.csv";
  std::filesystem::remove(csv);
  ASSERT_EQ(::mkfifo(csv.c_str(), 0600), 0);
  EXPECT_THAT(read([&] { (void)read_key_points(csv); }),
              HasSubstr("pipe.csv: cannot read key-point file: it is a FIFO"));
  std::filesystem::create_directories(dir / "folder.ply");
  EXPECT_THAT(read([&] { (void)read_point_cloud(dir / "folder.ply"); }),
              HasSubstr("folder.ply: cannot read point-cloud file: it is a directory"));
}

TEST(CloudIoFiles, UnknownExtensionAndMissingFile) {
  EXPECT_THAT(error_of([] { (void)read_point_cloud("cloud.obj"); }),
              AllOf(HasSubstr("cloud.obj"), HasSubstr("unknown point-cloud extension")));
  const auto missing = test_support::test_dir() / "missing.ply";
  EXPECT_THAT(error_of([&] { (void)read_point_cloud(missing); }),
              AllOf(HasSubstr("missing.ply"), HasSubstr("cannot open")));
  EXPECT_EQ(cloud_format_from_path("A.PLY"), CloudFormat::kPly);
  EXPECT_EQ(cloud_format_from_path("scan.txt"), CloudFormat::kXyz);
  EXPECT_FALSE(cloud_format_from_path("scan.csv").has_value());
}

}  // namespace
}  // namespace softgrasp::cloud
