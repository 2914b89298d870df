// Reading files, strict number parsing and token quoting.

#include "softgrasp/core/text.hpp"

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/test_support/test_files.hpp"

namespace softgrasp::core {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

TEST(Text, ReadFileNamesThePathAndWhatIsMissing) {
  const test_support::TempDir dir;
  const auto path = dir.write("a.txt", std::string("one\0two", 7));
  EXPECT_EQ(read_file(path, "test file", 1024), std::string("one\0two", 7));

  const auto missing = dir.path() / "absent.txt";
  const auto r = try_read_file(missing, "test file", 1024);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error(), missing.string() + ": cannot open test file: no such file");
  EXPECT_THAT(
      [&] { (void)read_file(missing, "test file", 1024); },
      ::testing::ThrowsMessage<InputError>(HasSubstr("absent.txt: cannot open test file: no such file")));
  EXPECT_THAT(try_read_file(dir.path(), "mesh", 1024).error(),
              HasSubstr(": cannot read mesh: it is a directory"));
}

// What try_read_file says about `path`, or "" if it read it (in bounded time:
// a FIFO without a writer must not block).
std::string read_error(const std::filesystem::path& path, std::size_t max_bytes = 1 << 20) {
  return test_support::finishes_within(std::chrono::seconds(10), [path, max_bytes] {
    auto text = try_read_file(path, "mesh", max_bytes);
    return text ? std::string() : text.error();
  });
}

TEST(Text, ReadFileNamesWhatAPathIsWhenItIsNoRegularFile) {
  const test_support::TempDir dir;
  const auto fifo = dir.path() / "cloud.ply";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_THAT(read_error(fifo), HasSubstr("cloud.ply: cannot read mesh: it is a FIFO"));

  EXPECT_THAT(read_error("/dev/null"), HasSubstr("/dev/null: cannot read mesh: it is a character device"));
  const auto zero = dir.path() / "zero.msh";
  std::filesystem::create_symlink("/dev/zero", zero);
  EXPECT_THAT(read_error(zero), AllOf(HasSubstr("zero.msh: cannot read mesh: it is a character device"),
                                      HasSubstr("/dev/zero")));
  const auto urandom = dir.path() / "urandom.msh";
  std::filesystem::create_symlink("/dev/urandom", urandom);
  EXPECT_THAT(read_error(urandom), HasSubstr("it is a character device"));

  const auto sub = dir.path() / "sub.msh";
  std::filesystem::create_directory(sub);
  EXPECT_THAT(read_error(sub), HasSubstr("sub.msh: cannot read mesh: it is a directory"));
  const auto to_dir = dir.path() / "link.msh";
  std::filesystem::create_symlink(sub, to_dir);
  EXPECT_THAT(read_error(to_dir), HasSubstr("link.msh: cannot read mesh: it is a directory"));

  const auto a = dir.path() / "a.msh";
  const auto b = dir.path() / "b.msh";
  std::filesystem::create_symlink(b, a);
  std::filesystem::create_symlink(a, b);
  EXPECT_THAT(read_error(a), HasSubstr("a.msh: cannot open mesh: too many levels of symbolic links"));

  const auto dangling = dir.path() / "dangling.msh";
  std::filesystem::create_symlink(dir.path() / "gone.msh", dangling);
  EXPECT_THAT(read_error(dangling),
              AllOf(HasSubstr("dangling.msh: cannot open mesh: no such file"), HasSubstr("gone.msh")));

  const auto under_file = dir.write("plain.txt", "x") / "inside.msh";
  EXPECT_THAT(read_error(under_file), HasSubstr("inside.msh: cannot open mesh: "));

  EXPECT_EQ(not_a_regular_file(dir.write("ok.msh", "x")), std::nullopt);
  EXPECT_THAT(not_a_regular_file(fifo).value_or(""), HasSubstr("it is a FIFO"));
}

TEST(Text, ReadFileRefusesAFileOverItsLimit) {
  const test_support::TempDir dir;
  const auto path = dir.write("big.csv", std::string(101, 'x'));
  EXPECT_EQ(read_error(path, 101), "");
  EXPECT_THAT(
      read_error(path, 100),
      HasSubstr("big.csv: cannot read mesh: it is 101 bytes, more than the 100 bytes a mesh may have"));
  // A sparse file is refused by its size, before anything is read.
  const auto sparse = dir.path() / "sparse.node";
  std::filesystem::resize_file(dir.write("sparse.node", ""), std::uintmax_t{1} << 40);
  EXPECT_THAT(read_error(sparse, std::size_t{1} << 28), HasSubstr("more than the 268435456 bytes (256 MiB)"));
}

TEST(Text, ReadFileCallsRunningOutOfDescriptorsASystemFailure) {
  // Out of file descriptors is the system failing under a good path: a
  // restart can fix it, a corrected file cannot, so it is no InputError.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  // The sanitizer runtimes need descriptors of their own to check the throw
  // (UBSan's vptr check reports a false "invalid vptr" without one); the
  // release pass runs this test.
  GTEST_SKIP() << "needs a process whose every descriptor may be taken: not under a sanitizer";
#endif
  const test_support::TempDir dir;
  const auto path = dir.write("scene.yaml", "x");
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_NOFILE, &saved), 0);
  rlimit low = saved;
  low.rlim_cur = 64;
  ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &low), 0);
  std::vector<int> taken;
  for (int fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC); fd >= 0;
       fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC))
    taken.push_back(fd);
  bool system_error = false;
  std::string what;
  try {
    (void)read_file(path, "scene file", 100);
  } catch (const SystemError& e) {
    system_error = true;
    what = e.what();
  } catch (const std::exception& e) {
    what = e.what();
  }
  for (const int fd : taken) ::close(fd);
  ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &saved), 0);
  EXPECT_TRUE(system_error) << what;
  EXPECT_THAT(what, AllOf(HasSubstr("scene.yaml"), HasSubstr("Too many open files")));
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

TEST(Text, EscapedKeepsPrintableAsciiOnly) {
  EXPECT_EQ(escaped("a b~"), "a b~");
  EXPECT_EQ(escaped(std::string("\x1b[0m\n\xc3\xa9\0", 8)), "\\x1b[0m\\x0a\\xc3\\xa9\\x00");
  EXPECT_TRUE(is_printable("x = 1"));
  EXPECT_EQ(name_text("vertex"), "vertex");
  EXPECT_EQ(name_text("\x1bvertex"), "'\\x1bvertex'");
  EXPECT_EQ(name_text(""), "''");
  EXPECT_FALSE(is_printable("tab\t"));
}

TEST(Text, TrimAndLowerCase) {
  EXPECT_EQ(trim(" \t a b\r\n"), "a b");
  EXPECT_EQ(trim("   "), "");
  EXPECT_EQ(to_lower("FIELDS x"), "fields x");
}

}  // namespace
}  // namespace softgrasp::core
