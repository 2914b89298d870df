// WatchdogGate: pet only when the loop advanced and was on time since the last check.

#include "softgrasp/rt/watchdog_gate.hpp"

#include <gtest/gtest.h>

namespace softgrasp::rt {
namespace {

LoopProgress at(std::uint64_t ticks, std::uint32_t consecutive = 0, std::uint64_t episodes = 0,
                bool running = true) {
  LoopProgress p;
  p.ticks = ticks;
  p.consecutive_overruns = consecutive;
  p.persistent_overrun_episodes = episodes;
  p.running = running;
  return p;
}

TEST(WatchdogGate, PetsWhileTicksAdvance) {
  WatchdogGate gate(10);
  EXPECT_TRUE(gate.should_pet(at(5)));
  EXPECT_TRUE(gate.should_pet(at(9)));
}

TEST(WatchdogGate, NoPetWhenStuck) {
  WatchdogGate gate(10);
  EXPECT_TRUE(gate.should_pet(at(5)));
  EXPECT_FALSE(gate.should_pet(at(5)));
  EXPECT_FALSE(gate.should_pet(at(0)));  // never started
}

TEST(WatchdogGate, NoPetBeforeTheLoopRunsOrAfterItStopped) {
  WatchdogGate gate(10);
  EXPECT_FALSE(gate.should_pet(at(0)));
  EXPECT_FALSE(gate.should_pet(at(100, 0, 0, false)));
}

TEST(WatchdogGate, NoPetDuringAPersistentOverrun) {
  WatchdogGate gate(3);
  EXPECT_TRUE(gate.should_pet(at(10, 2)));      // late but below the threshold
  EXPECT_FALSE(gate.should_pet(at(20, 3, 1)));  // in a persistent overrun now
  EXPECT_FALSE(gate.should_pet(at(30, 5, 1)));  // still in it
}

TEST(WatchdogGate, NoPetForAnEpisodeThatEndedBetweenChecks) {
  WatchdogGate gate(3);
  EXPECT_TRUE(gate.should_pet(at(10)));
  EXPECT_FALSE(gate.should_pet(at(20, 0, 1)));  // an episode began and ended since the last check
  EXPECT_TRUE(gate.should_pet(at(30, 0, 1)));   // recovered: petting resumes
}

}  // namespace
}  // namespace softgrasp::rt
