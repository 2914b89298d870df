// In-process concurrency checks (two threads, bounded in time and count):
// a reader racing a flat-out writer never accepts a torn payload; a ring
// delivers every message exactly once, in order. The multi-process versions
// are in test/slow/.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

#include "ipc_test_support.hpp"
#include "softgrasp/ipc/clock.hpp"
#include "softgrasp/ipc/latest_value_channel.hpp"
#include "softgrasp/ipc/ring_channel.hpp"
#include "stress_payload.hpp"

namespace softgrasp::ipc {
namespace {

using testing::ScopedSegmentName;
using testing::StressMessage;
using testing::StressPayload;

constexpr std::int64_t kCapNs = 1'000'000'000;  // 1 s per test
constexpr std::uint64_t kMaxUpdates = 2'000'000;

TEST(ThreadStress, SeqlockReaderNeverAcceptsATornPayload) {
  ScopedSegmentName name("tstress");
  LatestValueWriter<StressPayload> writer{WriterOptions(name)};
  LatestValueReader<StressPayload> reader{ReaderOptions(name)};
  std::atomic<bool> stop{false};
  std::thread producer([&] {
    StressPayload p;
    const std::int64_t end = monotonic_now_ns() + kCapNs;
    for (std::uint64_t n = 1; n <= kMaxUpdates && monotonic_now_ns() < end && !stop; ++n) {
      p.fill(n);
      writer.write(p);
    }
    stop = true;
  });
  std::uint64_t corrupt = 0, mismatched = 0, backwards = 0, last = 0;
  while (!stop) {
    const ReadInfo r = reader.read();
    if (!r.updated) continue;
    const StressPayload& v = reader.value();
    corrupt += v.intact() ? 0 : 1;
    mismatched += v.counter == r.sequence ? 0 : 1;
    backwards += r.sequence < last ? 1 : 0;
    last = r.sequence;
  }
  producer.join();
  const ReaderStats& s = reader.stats();
  std::printf("[ seqlock ] reads=%llu updated=%llu busy=%llu retries=%llu\n",
              static_cast<unsigned long long>(s.reads), static_cast<unsigned long long>(s.updated),
              static_cast<unsigned long long>(s.busy), static_cast<unsigned long long>(s.retries));
  EXPECT_EQ(corrupt, 0u);
  EXPECT_EQ(mismatched, 0u);
  EXPECT_EQ(backwards, 0u);
  EXPECT_GT(s.updated, 100u);
}

TEST(ThreadStress, RingDeliversEveryMessageOnceInOrder) {
  ScopedSegmentName name("rstress");
  WriterOptions wo(name);
  wo.ring_capacity = 64;
  RingWriter<StressMessage> writer(wo);
  RingReader<StressMessage> reader{ReaderOptions(name)};
  std::atomic<std::uint64_t> sent{0};
  std::atomic<bool> done{false};
  std::thread producer([&] {
    StressMessage m;
    const std::int64_t end = monotonic_now_ns() + kCapNs;
    std::uint64_t n = 1;
    for (; n <= kMaxUpdates && monotonic_now_ns() < end; ++n) {
      m.fill(n);
      while (!writer.push(m)) {
        if (monotonic_now_ns() >= end) break;
        std::this_thread::yield();
      }
    }
    sent = n - 1;
    done = true;
  });
  std::uint64_t expected = 1, corrupt = 0, out_of_order = 0;
  StressMessage out;
  while (true) {
    const ReadInfo r = reader.pop(out);
    if (r.updated) {
      corrupt += out.intact() ? 0 : 1;
      out_of_order += out.counter == expected ? 0 : 1;
      expected = out.counter + 1;
    } else if (done && reader.backlog() == 0) {
      break;
    }
  }
  producer.join();
  std::printf("[ ring ] sent=%llu refused=%llu\n", static_cast<unsigned long long>(sent.load()),
              static_cast<unsigned long long>(writer.dropped()));
  EXPECT_EQ(corrupt, 0u);
  EXPECT_EQ(out_of_order, 0u);
  // A refused push is retried with the same message; the last one may have
  // been abandoned at the time cap.
  EXPECT_GE(expected - 1 + 1, sent.load());
  EXPECT_GT(sent.load(), 1000u);
}

}  // namespace
}  // namespace softgrasp::ipc
