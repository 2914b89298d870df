// The line scanner: line numbers, tokens in each split mode, comments,
// binary bodies after a text header, and its error messages.

#include "softgrasp/core/line_scanner.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "softgrasp/core/error.hpp"

namespace softgrasp::core {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

std::vector<std::string> tokens(const LineScanner& s) { return {s.tokens().begin(), s.tokens().end()}; }

TEST(LineScanner, SkipsBlankAndCommentLinesAndCountsEveryLine) {
  const std::string text = "4 3 0 0\r\n\n# a comment\n  1 0.5\t2 # origin\n\n";
  LineScanner s(text, "cube.node", {.comment = '#'});
  ASSERT_TRUE(s.next());
  EXPECT_EQ(s.line_number(), 1);
  EXPECT_THAT(tokens(s), ElementsAre("4", "3", "0", "0"));
  EXPECT_EQ(s.line(), "4 3 0 0");
  ASSERT_TRUE(s.next());
  EXPECT_EQ(s.line_number(), 4);
  EXPECT_THAT(tokens(s), ElementsAre("1", "0.5", "2"));
  EXPECT_EQ(s.integer(0, "index"), 1);
  EXPECT_EQ(s.real(1, "x"), 0.5);
  EXPECT_FALSE(s.next());
}

/// The tokens of every line the scanner returns.
std::vector<std::vector<std::string>> all_tokens(std::string_view text, ScanOptions options) {
  LineScanner s(text, "t", options);
  std::vector<std::vector<std::string>> out;
  while (s.next()) out.push_back(tokens(s));
  return out;
}

using Lines = std::vector<std::vector<std::string>>;

TEST(LineScanner, CommaFieldsAreTrimmedAndEmptyFieldsKept) {
  EXPECT_EQ(all_tokens("x, y ,z\n1,,3\n\n2,\n", {.fields = Fields::kCommas}),
            (Lines{{"x", "y", "z"}, {"1", "", "3"}, {"2", ""}}));
  EXPECT_EQ(all_tokens("1 2,3\n", {.fields = Fields::kCommas}), (Lines{{"1 2", "3"}}));
}

TEST(LineScanner, WhitespaceOrCommas) {
  EXPECT_EQ(all_tokens("1,2,3\n  4 5 6 0 \n7, 8 ,9\n1,,3\n,1\n", {.fields = Fields::kWhitespaceOrCommas}),
            (Lines{{"1", "2", "3"}, {"4", "5", "6", "0"}, {"7", "8", "9"}, {"1", "", "3"}, {"", "1"}}));
}

TEST(LineScanner, OffsetIsWhereABinaryBodyStarts) {
  const std::string text = std::string("ply\nend_header\n") + std::string("\x01\n\x02", 3);
  LineScanner s(text, "b.ply");
  ASSERT_TRUE(s.next());
  ASSERT_TRUE(s.next());
  EXPECT_EQ(s.tokens()[0], "end_header");
  EXPECT_EQ(s.offset(), 15u);
  EXPECT_EQ(text.substr(s.offset()), std::string("\x01\n\x02", 3));
}

TEST(LineScanner, ErrorsNameTheFileAndLine) {
  const std::string text = "\n2 abc 1e999 -1 99999\n";
  LineScanner s(text, "m.msh");
  ASSERT_TRUE(s.next());
  EXPECT_EQ(s.where(), "m.msh:2");
  EXPECT_THAT([&] { s.fail("bad"); }, ThrowsMessage<InputError>("m.msh:2: bad"));
  EXPECT_THAT([&] { s.fail_at(1, "earlier"); }, ThrowsMessage<InputError>("m.msh:1: earlier"));
  EXPECT_THAT([&] { s.fail_file("empty"); }, ThrowsMessage<InputError>("m.msh: empty"));
  EXPECT_THAT([&] { s.expect_size(3, "a, b, c"); },
              ThrowsMessage<InputError>("m.msh:2: expected 3 values (a, b, c), found 5"));
  EXPECT_THAT([&] { s.expect_at_least(6, "six"); },
              ThrowsMessage<InputError>("m.msh:2: expected at least 6 values (six), found 5"));
  EXPECT_THAT([&] { (void)s.integer(1, "tag"); },
              ThrowsMessage<InputError>("m.msh:2: expected tag (an integer), found 'abc'"));
  EXPECT_THAT([&] { (void)s.real(2, "x"); },
              ThrowsMessage<InputError>("m.msh:2: expected x (a number), found '1e999'"));
  EXPECT_THAT([&] { (void)s.integer(7, "tag"); }, ThrowsMessage<InputError>("m.msh:2: missing tag"));
  EXPECT_THAT([&] { (void)s.count(3, "count"); },
              ThrowsMessage<InputError>(HasSubstr("count is negative (-1)")));
  EXPECT_THAT(
      [&] { (void)s.count(4, "count"); },
      ThrowsMessage<InputError>(HasSubstr("count is 99999, more than the 0 bytes after this line can hold")));
}

TEST(LineScanner, CountsAreBoundedByWhatTheRestOfTheTextCanHoldPerEntry) {
  // A header line, then 40 bytes: room for 5 entries of 8 bytes, not for 6.
  const std::string text = "5 6 40 41\n" + std::string(40, 'x');
  LineScanner s(text, "big.node");
  ASSERT_TRUE(s.next());
  EXPECT_EQ(s.count(0, "number of points", 8), 5);
  EXPECT_THAT([&] { (void)s.count(1, "number of points", 8); },
              ThrowsMessage<InputError>(
                  "big.node:1: number of points is 6, more than the 40 bytes after this line can hold "
                  "(at least 8 bytes each; wrong count or truncated file)"));
  EXPECT_EQ(s.count(2, "bytes"), 40);
  EXPECT_THAT([&] { (void)s.count(3, "bytes"); },
              ThrowsMessage<InputError>(HasSubstr("bytes is 41, more than the 40 bytes after this line")));
  const std::string tags = "2 7 8\n3 7 8\n";
  LineScanner t(tags, "e.msh");
  ASSERT_TRUE(t.next());
  EXPECT_EQ(t.count_on_line(0, "number of tags"), 2);
  ASSERT_TRUE(t.next());
  EXPECT_THAT(
      [&] { (void)t.count_on_line(0, "number of tags"); },
      ThrowsMessage<InputError>("e.msh:2: number of tags is 3, but only 2 values follow on the line"));
  // Counts at the edge of the integer range do not wrap.
  const std::string huge = "9223372036854775807\n";
  LineScanner h(huge, "h.node");
  ASSERT_TRUE(h.next());
  EXPECT_THAT([&] { (void)h.count(0, "n", 24); },
              ThrowsMessage<InputError>(HasSubstr("n is 9223372036854775807")));
}

TEST(LineScanner, NonFiniteRealsAreNamed) {
  const std::string text = "nan\n";
  LineScanner s(text, "f.node");
  ASSERT_TRUE(s.next());
  EXPECT_THAT([&] { (void)s.real(0, "x"); }, ThrowsMessage<InputError>("f.node:1: x is not finite ('nan')"));
}

}  // namespace
}  // namespace softgrasp::core
