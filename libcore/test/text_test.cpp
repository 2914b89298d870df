// Reading files, strict number parsing and token quoting.

#include "softgrasp/core/text.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "softgrasp/core/error.hpp"
#include "softgrasp/test_support/test_files.hpp"

namespace softgrasp::core {
namespace {

using ::testing::HasSubstr;

TEST(Text, ReadFileNamesThePathAndWhatIsMissing) {
  const test_support::TempDir dir;
  const auto path = dir.write("a.txt", std::string("one\0two", 7));
  EXPECT_EQ(read_file(path, "test file"), std::string("one\0two", 7));

  const auto missing = dir.path() / "absent.txt";
  const auto r = try_read_file(missing, "test file");
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error(), missing.string() + ": cannot open test file: no such file");
  EXPECT_THAT(
      [&] { (void)read_file(missing, "test file"); },
      ::testing::ThrowsMessage<InputError>(HasSubstr("absent.txt: cannot open test file: no such file")));
  EXPECT_THAT(try_read_file(dir.path(), "mesh").error(), HasSubstr(": cannot read mesh: it is a directory"));
}

TEST(Text, IntegersAreWholeTokens) {
  EXPECT_EQ(parse_integer("42"), 42);
  EXPECT_EQ(parse_integer("+7"), 7);
  EXPECT_EQ(parse_integer("-3"), -3);
  for (const char* bad : {"+-3", "4x", "2.5", "", "99999999999999999999"}) {
    EXPECT_FALSE(parse_integer(bad).has_value()) << bad;
  }
}

TEST(Text, RealsAreWholeTokensAndMayBeNonFinite) {
  EXPECT_EQ(parse_real("1.5e-3"), 1.5e-3);
  EXPECT_EQ(parse_real("+2"), 2.0);
  EXPECT_EQ(parse_real("-0.25"), -0.25);
  for (const char* bad : {"+-1", "1m", " 1", "", "1e999"}) EXPECT_FALSE(parse_real(bad).has_value()) << bad;
  EXPECT_TRUE(std::isnan(*parse_real("nan")));
  EXPECT_EQ(parse_real("-inf"), -std::numeric_limits<double>::infinity());
}

TEST(Text, QuoteTokenEscapesRawBytesAndShortens) {
  EXPECT_EQ(quote_token("abc"), "'abc'");
  EXPECT_EQ(quote_token(std::string("\x89PNG\r\0", 6)), "'\\x89PNG\\x0d\\x00'");
  EXPECT_EQ(quote_token(std::string(50, 'a')), "'" + std::string(40, 'a') + "...'");
}

TEST(Text, TrimAndLowerCase) {
  EXPECT_EQ(trim(" \t a b\r\n"), "a b");
  EXPECT_EQ(trim("   "), "");
  EXPECT_EQ(to_lower("FIELDS x"), "fields x");
}

}  // namespace
}  // namespace softgrasp::core
