#include "check/socketcan_check.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "fake_vcan.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::can {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

/// Runs `body` with a temporary FILE* and returns what it printed.
template <class Body>
std::string printed(int& status, Body body) {
  std::FILE* out = std::tmpfile();
  status = body(out);
  std::fflush(out);
  std::rewind(out);
  std::string text;
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, out)) > 0;) text.append(buffer, n);
  std::fclose(out);
  return text;
}

check::CheckOptions emulated(testing::FakeVcan& vcan) {
  check::CheckOptions options;
  options.api = &vcan;
  // The emulation wakes from a condition variable on a loaded test machine:
  // the 2 ms of the guest run would test the machine, not the check.
  options.deadline_tolerance_ns = 200'000'000;
  return options;
}

TEST(SocketCanCheck, PassesOnAnEmulatedVcan) {
  testing::FakeVcan vcan;
  int status = -1;
  const std::string out =
      printed(status, [&](std::FILE* f) { return check::run_socketcan_check("vcan0", emulated(vcan), f); });
  EXPECT_EQ(status, 0) << out;
  EXPECT_THAT(out, Not(HasSubstr("FAIL")));
  EXPECT_THAT(out, HasSubstr("ok   the receive filter passes and holds back what it should"));
  EXPECT_THAT(out, HasSubstr("ok   error frames drive the bus state"));
  EXPECT_THAT(out, HasSubstr("failed\n"));
}

TEST(SocketCanCheck, CatchesAFilterThatLetsEverythingThrough) {
  testing::FakeVcan vcan;
  vcan.ignore_filters = true;
  int status = -1;
  const std::string out =
      printed(status, [&](std::FILE* f) { return check::run_socketcan_check("vcan0", emulated(vcan), f); });
  EXPECT_EQ(status, 1);
  EXPECT_THAT(out, HasSubstr("FAIL the filter holds back 200#: received 200#"));
  EXPECT_THAT(out, HasSubstr("FAIL the receive filter passes and holds back what it should"));
}

TEST(SocketCanCheck, ANonexistentInterfaceIsAnInputError) {
  testing::FakeVcan vcan;
  EXPECT_THROW((void)check::run_socketcan_check("vcan1", emulated(vcan), stdout), core::InputError);
}

TEST(SocketCanCheck, DecodesACandumpLogOfTheCheck) {
  int status = -1;
  const std::string shipped = SOFTGRASP_SOURCE_DIR "/drivers/can/test/data/check_traffic_candump.log";
  std::string out = printed(status, [&](std::FILE* f) { return check::check_candump_log(shipped, f); });
  EXPECT_EQ(status, 0) << out;
  EXPECT_THAT(out, HasSubstr("91 frames, the check's traffic as expected"));

  const std::string truncated = ::testing::TempDir() + "/truncated_candump.log";
  {
    std::ifstream in(shipped);
    std::ofstream cut(truncated);
    std::string line;
    for (int i = 0; i < 50 && std::getline(in, line); ++i) cut << line << '\n';
  }
  out = printed(status, [&](std::FILE* f) { return check::check_candump_log(truncated, f); });
  EXPECT_EQ(status, 1);
  EXPECT_THAT(out,
              HasSubstr("the check's traffic differs: expected 85 frames, got 47 (first missing: 201#10)"));
}

}  // namespace
}  // namespace softgrasp::can
