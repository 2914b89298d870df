// arm_shutdown_deadline: a stop that hangs ends the process with its line
// and code; one that finishes in time exits as it would have. Each case
// runs in a forked child (gtest death tests): the deadline ends a process.

#include "shutdown_deadline.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <thread>

namespace {

using namespace std::chrono_literals;

// As the daemon stuck in dds_delete: the main thread never returns.
TEST(ShutdownDeadline, EndsAStopThatHangs) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EXIT(
      {
        softgrasp::daemon::arm_shutdown_deadline(200ms, 1);
        std::this_thread::sleep_for(30s);  // the hang
        std::exit(0);
      },
      ::testing::ExitedWithCode(1), "softgraspd: shutdown did not finish within 0.2 s; exiting with code 1");
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 20s) << "the deadline did not end the hang";
}

TEST(ShutdownDeadline, AStopInTimeExitsAsItWould) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        softgrasp::daemon::arm_shutdown_deadline(10s, 1);
        std::this_thread::sleep_for(50ms);
        std::exit(0);
      },
      ::testing::ExitedWithCode(0), "");
}

}  // namespace
