// The CLI's helpers on their own: every exception reaches an exit code and
// a message (report_exception), the one parser of numeric options
// (option_range.hpp) and the writing of output files (output_file.hpp).

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <new>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>

#include "commands.hpp"
#include "option_range.hpp"
#include "option_ranges.hpp"
#include "output_file.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::cli {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

struct Reported {
  int code;
  std::string err;
};

template <typename Throw>
Reported report(std::string_view command, Throw&& thrower) {
  ::testing::internal::CaptureStderr();
  int code = -1;
  try {
    thrower();
  } catch (...) {
    code = report_exception(command);
  }
  return {code, ::testing::internal::GetCapturedStderr()};
}

TEST(ReportException, MapsEveryKindOfExceptionToItsExitCode) {
  const Reported input = report("solve", [] { throw core::InputError("mesh.msh:3: bad node"); });
  EXPECT_EQ(input.code, kExitInput);
  EXPECT_EQ(input.err, "softgrasp solve: mesh.msh:3: bad node\n");

  const Reported fs_error = report("solve", [] {
    throw fs::filesystem_error("cannot", fs::path("/x"), std::make_error_code(std::errc::permission_denied));
  });
  EXPECT_EQ(fs_error.code, kExitInput);
  EXPECT_THAT(fs_error.err, HasSubstr("/x"));

  const Reported system = report("cmd", [] { throw core::SystemError("dds_create_participant failed", 5); });
  EXPECT_EQ(system.code, kExitFailed);
  EXPECT_EQ(system.err, "softgrasp cmd: failed: dds_create_participant failed\n");

  const Reported memory = report("mesh-info", [] { throw std::bad_alloc(); });
  EXPECT_EQ(memory.code, kExitFailed);
  EXPECT_THAT(memory.err, StartsWith("softgrasp mesh-info: failed: out of memory: "));

  const Reported length = report("plan", [] { (void)std::string().reserve(std::string().max_size() + 1); });
  EXPECT_EQ(length.code, kExitFailed);
  EXPECT_THAT(length.err, StartsWith("softgrasp plan: failed: "));

  const Reported other = report("goal", [] { throw 42; });
  EXPECT_EQ(other.code, kExitFailed);
  EXPECT_EQ(other.err, "softgrasp goal: failed: unknown error\n");
}

// What escapes the option parsing is reported by main() without a command.
TEST(ReportException, WithoutACommandNamesTheProgram) {
  const Reported r = report({}, [] { throw std::runtime_error("boom"); });
  EXPECT_EQ(r.code, kExitFailed);
  EXPECT_EQ(r.err, "softgrasp: failed: boom\n");
}

TEST(ReportException, AMessageOfAMegabyteIsPrintedWhole) {
  const std::string what(1 << 20, 'x');
  const Reported r = report("solve", [&] { throw core::InputError(what); });
  EXPECT_EQ(r.code, kExitInput);
  EXPECT_EQ(r.err.size(), what.size() + std::string("softgrasp solve: \n").size());
}

TEST(OptionRange, RefusesNanInfinityAndValuesPastTheBoundsWithOneMessage) {
  EXPECT_EQ(parse_in_range("nan", ranges::kReplyTimeout).error(),
            "expected a number of seconds in (0, 3600], got nan");
  EXPECT_EQ(parse_in_range("inf", ranges::kReplyTimeout).error(),
            "expected a number of seconds in (0, 3600], got inf");
  EXPECT_EQ(parse_in_range("-inf", ranges::kLongRun).error(),
            "expected a number of seconds (0: none) in [0, 604800], got -inf");
  EXPECT_EQ(parse_in_range("0", ranges::kReplyTimeout).error(),
            "expected a number of seconds in (0, 3600], got 0");
  EXPECT_EQ(parse_in_range("1e400", ranges::kReplyTimeout).error(),
            "expected a number of seconds in (0, 3600], got 1e400");
  EXPECT_EQ(parse_in_range("1e-300", ranges::kWorldStiffness).error(),
            "expected a factor on the scene's Young's modulus in [0.01, 100], got 1e-300");
  EXPECT_EQ(*parse_in_range("3600", ranges::kReplyTimeout), 3600.0);
  EXPECT_EQ(*parse_in_range("+0.5", ranges::kReplyTimeout), 0.5);
}

TEST(OptionRange, CountsAreWholeNumbersWithinTheirBounds) {
  EXPECT_EQ(parse_in_range("1000000000", ranges::kLoadSteps).error(),
            "expected a count of load steps (0: the solver's default) in [0, 1000], got 1000000000");
  EXPECT_EQ(parse_in_range("2.5", ranges::kMaxSteps).error(),
            "expected a count of closed-loop steps in [1, 10000], got 2.5");
  EXPECT_EQ(parse_in_range("99999999999999999999", ranges::kTrials).error(),
            "expected a count of targets in [1, 10000], got 99999999999999999999");
  EXPECT_EQ(parse_in_range("ten", ranges::kTrials).error(),
            "expected a count of targets in [1, 10000], got 'ten'");
  EXPECT_EQ(parse_in_range("", ranges::kTrials).error(), "expected a count of targets in [1, 10000], got ''");
  EXPECT_EQ(parse_in_range("3", ranges::kArms).error(), "expected a count of arms in [1, 2], got 3");
  EXPECT_EQ(*parse_in_range("1000", ranges::kLoadSteps), 1000);
}

// Cyclone reads 0xffffffff as DDS_DOMAIN_DEFAULT ("the configuration's
// domain"): it must be refused, not passed on; so must a negative number
// that would wrap.
TEST(OptionRange, DomainIdsAreTheDaemons) {
  EXPECT_EQ(parse_in_range("4294967295", ranges::kDomain).error(),
            "expected a DDS domain id in [0, 230], got 4294967295");
  EXPECT_EQ(parse_in_range("-1", ranges::kDomain).error(), "expected a DDS domain id in [0, 230], got -1");
  EXPECT_EQ(parse_in_range("231", ranges::kDomain).error(), "expected a DDS domain id in [0, 230], got 231");
  EXPECT_EQ(*parse_in_range("230", ranges::kDomain), 230u);
}

TEST(OptionRange, SeedsSpanTheirWholeType) {
  EXPECT_EQ(*parse_in_range("18446744073709551615", ranges::kSeed), UINT64_MAX);
  EXPECT_EQ(parse_in_range("-1", ranges::kSeed).error(),
            "expected a seed in [0, 18446744073709551615], got -1");
}

TEST(OptionRange, AGarbageTokenIsCutAndEscaped) {
  const std::string garbage = std::string("\x01\x02") + std::string(100, 'z');
  const std::string message = parse_in_range(garbage, ranges::kTop).error();
  EXPECT_THAT(message, HasSubstr("got '\\x01\\x02zz"));
  EXPECT_LT(message.size(), 120u);
}

class OutputFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("softgrasp_cli_unit_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// The names in dir_, sorted, joined by spaces.
  std::string listing() const {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.insert(e.path().filename().string());
    std::string out;
    for (const auto& n : names) out += (out.empty() ? "" : " ") + n;
    return out;
  }
  static std::string refusal(const fs::path& path) {
    try {
      write_output_file(path, "--csv", [](std::ostream& out) { out << "x\n"; });
    } catch (const core::InputError& e) {
      return e.what();
    }
    return "accepted";
  }

  fs::path dir_;
};

TEST_F(OutputFile, IsWrittenWholeAndLeavesNoTemporary) {
  const fs::path out = dir_ / "u.csv";
  write_output_file(out, "--csv", [](std::ostream& o) { o << "tag,ux\n1,0\n"; });
  std::ifstream in(out);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "tag,ux\n1,0\n");
  EXPECT_EQ(listing(), "u.csv");
}

TEST_F(OutputFile, AFailingWriterKeepsTheOldFileAndLeavesNoTemporary) {
  const fs::path out = dir_ / "u.csv";
  std::ofstream(out) << "old\n";
  EXPECT_THROW(write_output_file(out, "--csv",
                                 [](std::ostream& o) {
                                   o << "half";
                                   throw std::runtime_error("computation failed");
                                 }),
               std::runtime_error);
  std::ifstream in(out);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "old");
  EXPECT_EQ(listing(), "u.csv");
}

TEST_F(OutputFile, ADirectoryOrAMissingDirectoryIsRefusedByName) {
  EXPECT_EQ(refusal(dir_), "--csv " + dir_.string() + ": is a directory; expected a file name");
  EXPECT_EQ(refusal(dir_ / "nope" / "u.csv"), "--csv " + (dir_ / "nope" / "u.csv").string() +
                                                  ": the directory " + (dir_ / "nope").string() +
                                                  " does not exist");
  std::ofstream(dir_ / "file") << "x";
  EXPECT_EQ(refusal(dir_ / "file" / "u.csv"), "--csv " + (dir_ / "file" / "u.csv").string() + ": " +
                                                  (dir_ / "file").string() + " is not a directory");
  EXPECT_EQ(listing(), "file");
}

TEST_F(OutputFile, AFifoOrALinkLoopIsRefused) {
  ASSERT_EQ(::mkfifo((dir_ / "fifo").c_str(), 0600), 0);
  EXPECT_THAT(refusal(dir_ / "fifo"), HasSubstr("fifo: is a FIFO, not a regular file"));
  fs::create_symlink(dir_ / "b", dir_ / "a");
  fs::create_symlink(dir_ / "a", dir_ / "b");
  EXPECT_THAT(refusal(dir_ / "a"), HasSubstr("cannot follow the symbolic link"));
  EXPECT_EQ(listing(), "a b fifo");
}

TEST_F(OutputFile, ALinkToAFileReplacesTheFileItNames) {
  fs::create_directories(dir_ / "real");
  std::ofstream(dir_ / "real" / "u.csv") << "old\n";
  fs::create_symlink(dir_ / "real" / "u.csv", dir_ / "link.csv");
  write_output_file(dir_ / "link.csv", "--csv", [](std::ostream& o) { o << "new\n"; });
  EXPECT_TRUE(fs::is_symlink(dir_ / "link.csv"));
  std::ifstream in(dir_ / "real" / "u.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "new");
}

TEST_F(OutputFile, ADirectoryIsCreatedOrRefusedWhenItIsAFile) {
  prepare_output_directory(dir_ / "a" / "b", "--out");
  EXPECT_TRUE(fs::is_directory(dir_ / "a" / "b"));
  std::ofstream(dir_ / "f") << "x";
  try {
    prepare_output_directory(dir_ / "f", "--out");
    ADD_FAILURE() << "a file accepted as an output directory";
  } catch (const core::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--out " + (dir_ / "f").string() + ": is a file; expected a directory");
  }
}

}  // namespace
}  // namespace softgrasp::cli
