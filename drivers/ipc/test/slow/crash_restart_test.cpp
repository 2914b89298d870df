// The producer process is SIGKILLed at random moments (a flat-out writer is
// inside write() most of the time, so many kills land mid-write), and once
// deliberately between the two sequence increments; each time a new
// producer is started. The reader, in this process, is never re-created: it
// must go stale/torn, never accept a torn payload, and come back fresh with
// the next generation.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <random>
#include <string>

#include "e2e_support.hpp"
#include "ipc_test_support.hpp"

namespace softgrasp::ipc {
namespace {

using namespace std::chrono_literals;
using testing::ChildProcess;
using testing::parse_fields;
using testing::peer;
using testing::poll_until;
using testing::ScopedSegmentName;
using testing::StressPayload;
using testing::Verified;

constexpr int kRandomKills = 6;

bool fresh_of(const ReadInfo& r, std::uint64_t generation) {
  return r.status == Status::kFresh && r.updated && r.generation == generation;
}

TEST(E2eCrashRestart, KilledProducersAreDetectedAndRestartedOnesPickedUp) {
  ScopedSegmentName name("crash");
  ReaderOptions o(name);
  o.stale_after_ns = 30'000'000;
  o.reattach_interval_ns = 2'000'000;
  LatestValueReader<StressPayload> reader(o);
  Verified verified;
  std::random_device seed_source;
  const unsigned seed = seed_source();
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> run_ms(10, 120);
  int ended_torn = 0, ended_stale = 0;
  std::uint64_t generation = 0;

  for (int cycle = 0; cycle < kRandomKills; ++cycle) {
    SCOPED_TRACE("cycle " + std::to_string(cycle) + ", seed " + std::to_string(seed));
    ChildProcess writer(peer({"write-latest", "--name", name, "--duration-ms", "4000"}));
    const auto ready = writer.wait_for_line("ready", 5s);
    ASSERT_TRUE(ready.has_value());
    ++generation;
    ASSERT_EQ(static_cast<std::uint64_t>(parse_fields(*ready)["gen"]), generation);
    ReadInfo r = poll_until(reader, verified, 3s, [&](const ReadInfo& i) { return fresh_of(i, generation); });
    ASSERT_TRUE(fresh_of(r, generation)) << to_string(r.status) << " " << reader.status_message();
    // Run a random while, then kill wherever the writer happens to be.
    const auto run = std::chrono::milliseconds(run_ms(rng));
    poll_until(reader, verified, run, [](const ReadInfo&) { return false; });
    writer.kill(SIGKILL);
    EXPECT_EQ(writer.wait(), -SIGKILL);
    r = poll_until(reader, verified, 2s,
                   [](const ReadInfo& i) { return i.status == Status::kStale || i.status == Status::kTorn; });
    ASSERT_TRUE(r.status == Status::kStale || r.status == Status::kTorn) << to_string(r.status);
    (r.status == Status::kTorn ? ended_torn : ended_stale)++;
  }

  {
    SCOPED_TRACE("deliberate mid-write kill");
    ChildProcess writer(
        peer({"write-latest", "--name", name, "--duration-ms", "4000", "--stall-after", "200000"}));
    ASSERT_TRUE(writer.wait_for_line("ready", 5s).has_value());
    ++generation;
    ReadInfo first =
        poll_until(reader, verified, 3s, [&](const ReadInfo& i) { return fresh_of(i, generation); });
    ASSERT_TRUE(fresh_of(first, generation)) << to_string(first.status);
    const auto stalled = writer.wait_for_line("stalled", 10s);
    ASSERT_TRUE(stalled.has_value());
    const auto last_complete = static_cast<std::uint64_t>(parse_fields(*stalled)["seq"]);
    // Alive but stuck inside write(): busy, then torn once the heartbeat ages.
    ReadInfo r =
        poll_until(reader, verified, 2s, [](const ReadInfo& i) { return i.status == Status::kTorn; });
    ASSERT_EQ(r.status, Status::kTorn) << reader.status_message();
    EXPECT_FALSE(r.updated);
    writer.kill(SIGKILL);
    writer.wait();
    r = reader.read();
    EXPECT_EQ(r.status, Status::kTorn);
    EXPECT_FALSE(r.updated);
    EXPECT_EQ(verified.last_generation, generation);
    EXPECT_LE(verified.last_sequence, last_complete) << "nothing past the last completed write";
    ++ended_torn;
  }

  ChildProcess writer(peer({"write-latest", "--name", name, "--duration-ms", "2000", "--period-us", "200"}));
  ASSERT_TRUE(writer.wait_for_line("ready", 5s).has_value());
  ++generation;
  const ReadInfo r =
      poll_until(reader, verified, 3s, [&](const ReadInfo& i) { return fresh_of(i, generation); });
  EXPECT_TRUE(fresh_of(r, generation)) << to_string(r.status);

  const ReaderStats& s = reader.stats();
  std::printf(
      "[ crash ] seed=%u kills=%d ended torn=%d stale=%d | accepted=%llu busy=%llu torn reads=%llu "
      "retries=%llu attaches=%llu corrupt=%llu\n",
      seed, kRandomKills + 1, ended_torn, ended_stale, static_cast<unsigned long long>(verified.updated),
      static_cast<unsigned long long>(s.busy), static_cast<unsigned long long>(s.torn),
      static_cast<unsigned long long>(s.retries), static_cast<unsigned long long>(s.attaches),
      static_cast<unsigned long long>(verified.corrupt));
  EXPECT_EQ(verified.corrupt, 0u);
  EXPECT_EQ(verified.mismatched, 0u);
  EXPECT_EQ(verified.backwards, 0u);
  EXPECT_EQ(s.attaches, generation) << "one attach per producer, reader never re-created";
}

}  // namespace
}  // namespace softgrasp::ipc
