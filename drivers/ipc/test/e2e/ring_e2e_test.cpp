// A ring across processes: lossless when the producer retries, and when it
// drops instead, every loss is accounted for by the drop counter.
#include <gtest/gtest.h>
#include <sched.h>
#include <time.h>

#include <chrono>
#include <cstdio>
#include <string>

#include "e2e_support.hpp"
#include "ipc_test_support.hpp"
#include "softgrasp/ipc/ring_channel.hpp"

namespace softgrasp::ipc {
namespace {

using namespace std::chrono_literals;
using testing::ChildProcess;
using testing::parse_fields;
using testing::peer;
using testing::ScopedSegmentName;
using testing::StressMessage;

constexpr std::int64_t kCount = 200'000;

struct Drained {
  std::uint64_t received = 0, corrupt = 0, out_of_order = 0, gaps = 0, last = 0;
};

// Pops until the producer is gone and the ring is empty (or 8 s).
// `slow` sleeps now and then so a flat-out producer overflows the ring.
Drained drain(RingReader<StressMessage>& reader, bool slow) {
  Drained d;
  StressMessage m;
  std::uint64_t next = 1;
  const std::int64_t end = monotonic_now_ns() + 8'000'000'000;
  while (monotonic_now_ns() < end) {
    const ReadInfo r = reader.pop(m);
    if (r.updated) {
      ++d.received;
      d.corrupt += m.intact() ? 0 : 1;
      if (m.counter < next) ++d.out_of_order;
      d.gaps += m.counter - next;  // drop-newest: skipped counters were refused
      next = m.counter + 1;
      d.last = m.counter;
      if (slow && d.received % 64 == 0) {
        const timespec ts{0, 200'000};
        nanosleep(&ts, nullptr);
      }
    } else if (r.status == Status::kEmpty) {
      sched_yield();  // two shared cores: let the producer run
    } else if (r.status == Status::kStale) {
      // With the 10 s timeout below this means `closed`: the producer exited
      // and everything it queued has been read. (A short timeout would
      // mistake a producer descheduled on a loaded machine for a dead one.)
      break;
    }
  }
  return d;
}

TEST(E2eRing, RetryingProducerLosesNothing) {
  ScopedSegmentName name("ringretry");
  ReaderOptions o(name);
  o.stale_after_ns = 10'000'000'000;
  RingReader<StressMessage> reader(o);
  ChildProcess writer(peer({"write-ring", "--name", name, "--count", std::to_string(kCount), "--capacity",
                            "64", "--on-full", "retry", "--duration-ms", "5000"}));
  ASSERT_TRUE(writer.wait_for_line("ready", 5s).has_value());
  const Drained d = drain(reader, false);
  const auto done = writer.wait_for_line("done", 5s);
  ASSERT_TRUE(done.has_value());
  auto f = parse_fields(*done);
  std::printf("[ ring retry ] sent=%lld refused(retried)=%lld received=%llu\n",
              static_cast<long long>(f["sent"]), static_cast<long long>(f["refused"]),
              static_cast<unsigned long long>(d.received));
  // Bounded by count and time (5 s): on a loaded machine fewer than kCount
  // may be sent; every one that was must arrive, once, in order.
  EXPECT_GT(f["sent"], 1000);
  EXPECT_EQ(d.received, static_cast<std::uint64_t>(f["sent"]));
  EXPECT_EQ(d.corrupt, 0u);
  EXPECT_EQ(d.out_of_order, 0u);
  EXPECT_EQ(d.gaps, 0u);
}

TEST(E2eRing, DroppingProducerAccountsForEveryLoss) {
  ScopedSegmentName name("ringdrop");
  ReaderOptions o(name);
  o.stale_after_ns = 10'000'000'000;
  RingReader<StressMessage> reader(o);
  ChildProcess writer(peer({"write-ring", "--name", name, "--count", std::to_string(kCount), "--capacity",
                            "16", "--on-full", "drop", "--duration-ms", "5000"}));
  ASSERT_TRUE(writer.wait_for_line("ready", 5s).has_value());
  const Drained d = drain(reader, true);
  const auto done = writer.wait_for_line("done", 5s);
  ASSERT_TRUE(done.has_value());
  auto f = parse_fields(*done);
  std::printf("[ ring drop ] sent=%lld dropped=%lld received=%llu\n", static_cast<long long>(f["sent"]),
              static_cast<long long>(f["dropped"]), static_cast<unsigned long long>(d.received));
  const auto sent = static_cast<std::uint64_t>(f["sent"]);
  EXPECT_GT(f["dropped"], 0) << "the slow consumer should have overflowed the ring";
  EXPECT_EQ(reader.dropped(), static_cast<std::uint64_t>(f["dropped"]));
  EXPECT_EQ(d.received + static_cast<std::uint64_t>(f["dropped"]), sent);
  // Each refused message is a hole in the received counters (or after the last one).
  EXPECT_EQ(d.gaps + (sent - d.last), static_cast<std::uint64_t>(f["dropped"]));
  EXPECT_EQ(d.corrupt, 0u);
  EXPECT_EQ(d.out_of_order, 0u);
}

// An arm driver (the ring's consumer) is SIGKILLed while the daemon keeps
// queueing moves until the ring is full; its restarted successor must
// never be handed one of them: it starts with what is pushed after it.
TEST(E2eRing, RestartedConsumerIsNeverHandedTheBacklog) {
  ScopedSegmentName name("ringrestart");
  WriterOptions w(name);
  w.ring_capacity = 64;
  RingWriter<StressMessage> daemon(w);
  StressMessage m;
  std::uint64_t counter = 0;
  {
    ChildProcess driver(peer({"read-ring", "--name", name, "--count", "1000000", "--duration-ms", "10000"}));
    ASSERT_TRUE(driver.wait_for_line("ready", 5s).has_value());
    driver.kill(SIGKILL);
    (void)driver.wait();
  }
  // The moves queued while no driver runs: the ring fills, then refuses.
  while (counter < 100) {
    m.fill(++counter);
    (void)daemon.push(m);
  }
  ASSERT_EQ(daemon.dropped(), 100u - 64u);
  ChildProcess restarted(peer({"read-ring", "--name", name, "--count", "1", "--duration-ms", "10000"}));
  const auto ready = restarted.wait_for_line("ready", 5s);
  ASSERT_TRUE(ready.has_value());
  EXPECT_EQ(parse_fields(*ready)["discarded"], 64);
  m.fill(1000);  // the first command after the restart
  ASSERT_TRUE(daemon.push(m));
  const auto done = restarted.wait_for_line("done", 10s);
  ASSERT_TRUE(done.has_value());
  auto f = parse_fields(*done);
  EXPECT_EQ(f["received"], 1);
  EXPECT_EQ(f["first"], 1000) << "the restarted consumer was handed a move queued before it started";
}

}  // namespace
}  // namespace softgrasp::ipc
