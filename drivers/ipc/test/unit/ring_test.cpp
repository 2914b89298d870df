#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "ipc_test_support.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/ipc/errors.hpp"
#include "softgrasp/ipc/latest_value_channel.hpp"
#include "softgrasp/ipc/ring_channel.hpp"
#include "stress_payload.hpp"

namespace softgrasp::ipc {
namespace {

using testing::advance_fake_clock;
using testing::fake_now_ns;
using ::testing::HasSubstr;
using testing::ScopedSegmentName;
using testing::StressMessage;

constexpr std::int64_t kMs = 1'000'000;

WriterOptions writer_options(const std::string& name, std::uint32_t capacity) {
  WriterOptions o(name);
  o.ring_capacity = capacity;
  o.clock = &fake_now_ns;
  return o;
}

ReaderOptions reader_options(const std::string& name) {
  ReaderOptions o(name);
  o.clock = &fake_now_ns;
  o.stale_after_ns = 10 * kMs;
  o.reattach_interval_ns = 0;
  return o;
}

StressMessage message(std::uint64_t n) {
  StressMessage m;
  m.fill(n);
  return m;
}

TEST(Ring, DeliversInOrderWithIndexAndWriteTime) {
  ScopedSegmentName name("fifo");
  RingWriter<StressMessage> writer(writer_options(name, 8));
  RingReader<StressMessage> reader(reader_options(name));
  StressMessage out;
  EXPECT_EQ(reader.pop(out).status, Status::kEmpty);
  for (std::uint64_t n = 1; n <= 5; ++n) ASSERT_TRUE(writer.push(message(n)));
  EXPECT_EQ(reader.backlog(), 5u);
  for (std::uint64_t n = 1; n <= 5; ++n) {
    const ReadInfo r = reader.pop(out);
    ASSERT_EQ(r.status, Status::kFresh);
    ASSERT_TRUE(r.updated);
    EXPECT_EQ(r.sequence, n);
    EXPECT_EQ(r.write_time_ns, fake_now_ns());
    EXPECT_EQ(out.counter, n);
    EXPECT_TRUE(out.intact());
  }
  const ReadInfo empty = reader.pop(out);
  EXPECT_EQ(empty.status, Status::kEmpty);
  EXPECT_FALSE(empty.updated);
}

TEST(Ring, OverflowDropsTheNewestAndCountsIt) {
  ScopedSegmentName name("overflow");
  RingWriter<StressMessage> writer(writer_options(name, 4));
  RingReader<StressMessage> reader(reader_options(name));
  for (std::uint64_t n = 1; n <= 4; ++n) EXPECT_TRUE(writer.push(message(n)));
  EXPECT_FALSE(writer.push(message(5)));
  EXPECT_FALSE(writer.push(message(6)));
  EXPECT_EQ(writer.dropped(), 2u);
  EXPECT_EQ(reader.dropped(), 2u);  // visible to the consumer too
  StressMessage out;
  for (std::uint64_t n = 1; n <= 4; ++n) {
    ASSERT_TRUE(reader.pop(out).updated);
    EXPECT_EQ(out.counter, n) << "the queued (older) messages survive";
  }
  EXPECT_EQ(reader.pop(out).status, Status::kEmpty);
  EXPECT_TRUE(writer.push(message(7)));  // room again
  ASSERT_TRUE(reader.pop(out).updated);
  EXPECT_EQ(out.counter, 7u);
}

TEST(Ring, WrapsAroundManyTimes) {
  ScopedSegmentName name("wrap");
  RingWriter<StressMessage> writer(writer_options(name, 8));
  RingReader<StressMessage> reader(reader_options(name));
  StressMessage out;
  std::uint64_t next_push = 1;
  std::uint64_t next_pop = 1;
  for (int round = 0; round < 500; ++round) {
    for (int k = 0; k < 1 + round % 8; ++k) ASSERT_TRUE(writer.push(message(next_push++)));
    while (reader.pop(out).updated) {
      ASSERT_EQ(out.counter, next_pop++);
      ASSERT_TRUE(out.intact());
    }
  }
  EXPECT_EQ(next_pop, next_push);
  EXPECT_EQ(writer.dropped(), 0u);
}

TEST(Ring, CapacityMustBeAPowerOfTwo) {
  ScopedSegmentName name("capacity");
  for (std::uint32_t bad : {0u, 3u, 48u, 1u << 17}) {
    try {
      RingWriter<StressMessage> writer(writer_options(name, bad));
      FAIL() << bad;
    } catch (const core::InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("ring_capacity " + std::to_string(bad)));
    }
  }
  EXPECT_NO_THROW(RingWriter<StressMessage>(writer_options(name, 1)));
}

TEST(Ring, SecondConsumerIsRefused) {
  ScopedSegmentName name("consumers");
  RingWriter<StressMessage> writer(writer_options(name, 8));
  RingReader<StressMessage> first(reader_options(name));
  EXPECT_THROW(RingReader<StressMessage>{reader_options(name)}, ChannelConflictError);
}

TEST(Ring, DiscardBacklogSkipsWhatIsQueued) {
  ScopedSegmentName name("discard");
  RingWriter<StressMessage> writer(writer_options(name, 8));
  RingReader<StressMessage> reader(reader_options(name));
  for (std::uint64_t n = 1; n <= 3; ++n) ASSERT_TRUE(writer.push(message(n)));
  EXPECT_EQ(reader.discard_backlog(), 3u);
  StressMessage out;
  EXPECT_EQ(reader.pop(out).status, Status::kEmpty);
  ASSERT_TRUE(writer.push(message(4)));
  ASSERT_TRUE(reader.pop(out).updated);
  EXPECT_EQ(out.counter, 4u);
}

TEST(Ring, QueuedMessagesOfADeadProducerAreDeliveredAsStale) {
  ScopedSegmentName name("deadprod");
  auto writer = std::make_unique<RingWriter<StressMessage>>(writer_options(name, 8));
  RingReader<StressMessage> reader(reader_options(name));
  ASSERT_TRUE(writer->push(message(1)));
  ASSERT_TRUE(writer->push(message(2)));
  advance_fake_clock(11 * kMs);
  StressMessage out;
  ReadInfo r = reader.pop(out);
  EXPECT_EQ(r.status, Status::kStale);
  EXPECT_TRUE(r.updated);
  EXPECT_EQ(out.counter, 1u);
  EXPECT_TRUE(reader.pop(out).updated);
  r = reader.pop(out);
  EXPECT_EQ(r.status, Status::kStale);
  EXPECT_FALSE(r.updated);

  // Restart: a new, empty ring of the next generation.
  writer.reset();
  RingWriter<StressMessage> restarted(writer_options(name, 8));
  ASSERT_TRUE(restarted.push(message(10)));
  r = reader.pop(out);
  EXPECT_EQ(r.status, Status::kFresh);
  EXPECT_EQ(r.generation, 2u);
  EXPECT_EQ(r.sequence, 1u);
  EXPECT_EQ(out.counter, 10u);
}

TEST(Ring, LatestValueSegmentIsIncompatibleForARingReader) {
  ScopedSegmentName name("ringkind");
  LatestValueWriter<StressMessage> writer{WriterOptions(name)};
  RingReader<StressMessage> reader(reader_options(name));
  StressMessage out;
  EXPECT_EQ(reader.pop(out).status, Status::kIncompatible);
  ASSERT_TRUE(reader.incompatibility().has_value());
  EXPECT_EQ(reader.incompatibility()->field, HeaderField::kKind);
}

TEST(Ring, AbsentUntilTheProducerStarts) {
  ScopedSegmentName name("ringabsent");
  RingReader<StressMessage> reader(reader_options(name));
  StressMessage out;
  EXPECT_EQ(reader.pop(out).status, Status::kAbsent);
  EXPECT_EQ(reader.backlog(), 0u);
  RingWriter<StressMessage> writer(writer_options(name, 2));
  ASSERT_TRUE(writer.push(message(1)));
  EXPECT_TRUE(reader.pop(out).updated);
}

}  // namespace
}  // namespace softgrasp::ipc
