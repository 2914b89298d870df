// After setup, the read and write paths allocate nothing, including the
// paths taken when a producer dies and is replaced (re-attach).
#include <gtest/gtest.h>

#include <memory>

#include "ipc_test_support.hpp"
#include "softgrasp/ipc/latest_value_channel.hpp"
#include "softgrasp/ipc/payloads.hpp"
#include "softgrasp/ipc/ring_channel.hpp"
#include "softgrasp/test_support/alloc_counter.hpp"

namespace softgrasp::ipc {
namespace {

using testing::advance_fake_clock;
using testing::fake_now_ns;
using testing::ScopedSegmentName;

constexpr std::int64_t kMs = 1'000'000;

template <class T>
void expect_no_allocations_for_latest_value() {
  ScopedSegmentName name("alloc");
  WriterOptions wo(name);
  wo.clock = &fake_now_ns;
  auto writer = std::make_unique<LatestValueWriter<T>>(wo);
  ReaderOptions ro(name);
  ro.clock = &fake_now_ns;
  ro.stale_after_ns = 10 * kMs;
  ro.reattach_interval_ns = 0;
  LatestValueReader<T> reader(ro);
  auto value = std::make_unique<T>();
  auto copy = std::make_unique<T>();

  {
    softgrasp::test_support::AllocationCounter counter;
    for (int i = 0; i < 200; ++i) {
      value->frame_id = static_cast<std::uint64_t>(i);
      writer->write(*value);
      writer->heartbeat();
      (void)reader.read();
      (void)reader.read_if_new();
      (void)reader.read_if_new();
      (void)reader.read_into(*copy);
    }
    advance_fake_clock(20 * kMs);  // stale path, with re-checks of the name
    (void)reader.read();
    writer->abandon_write_for_testing(*value, 16);
    (void)reader.read();  // torn path
    EXPECT_EQ(counter.allocations(), 0u);
  }
  // Producer dies and is replaced (setup allocations are allowed here) ...
  writer.reset();
  LatestValueWriter<T> restarted(wo);
  restarted.write(*value);
  {
    // ... and the reader's switch to the new segment allocates nothing.
    softgrasp::test_support::AllocationCounter counter;
    const ReadInfo r = reader.read();
    EXPECT_EQ(r.status, Status::kFresh);
    EXPECT_EQ(r.generation, 2u);
    EXPECT_EQ(counter.allocations(), 0u);
  }
}

TEST(NoAllocation, KeyPointObservationChannel) {
  expect_no_allocations_for_latest_value<KeyPointObservation>();
}

TEST(NoAllocation, PointCloudChannel) { expect_no_allocations_for_latest_value<PointCloud>(); }

TEST(NoAllocation, ArmStateChannelAndAbsentReader) {
  ScopedSegmentName name("allocarm");
  ReaderOptions ro(name);
  ro.reattach_interval_ns = 0;
  LatestValueReader<ArmState> reader(ro);
  {
    softgrasp::test_support::AllocationCounter counter;
    for (int i = 0; i < 100; ++i) EXPECT_EQ(reader.read().status, Status::kAbsent);  // shm_open ENOENT path
    EXPECT_EQ(counter.allocations(), 0u);
  }
  LatestValueWriter<ArmState> writer{WriterOptions(name)};
  ArmState s{};
  {
    softgrasp::test_support::AllocationCounter counter;
    for (int i = 0; i < 100; ++i) {
      s.time_ns = i;
      writer.write(s);
      EXPECT_EQ(reader.read().status, Status::kFresh);
    }
    EXPECT_EQ(counter.allocations(), 0u);
  }
}

TEST(NoAllocation, GripperCommandRing) {
  ScopedSegmentName name("allocring");
  WriterOptions wo(name);
  wo.ring_capacity = 16;
  RingWriter<GripperCommand> writer(wo);
  ReaderOptions ro(name);
  ro.reattach_interval_ns = 0;
  RingReader<GripperCommand> reader(ro);
  GripperCommand c{};
  GripperCommand out{};
  softgrasp::test_support::AllocationCounter counter;
  for (std::uint64_t i = 1; i <= 100; ++i) {
    c.sequence = i;
    for (int k = 0; k < 20; ++k) (void)writer.push(c);  // includes full (dropped) pushes
    while (reader.pop(out).updated) {
    }
    (void)reader.backlog();
    (void)reader.dropped();
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_GT(writer.dropped(), 0u);
}

}  // namespace
}  // namespace softgrasp::ipc
