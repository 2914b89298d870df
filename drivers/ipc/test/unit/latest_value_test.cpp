// Behaviour of latest-value channels within one process: statuses,
// staleness by heartbeat (injected clock), restart pick-up, torn slots,
// single-producer enforcement, permissions.
#include <gmock/gmock.h>
#include <grp.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <memory>
#include <optional>
#include <string>

#include "ipc_test_support.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/ipc/errors.hpp"
#include "softgrasp/ipc/latest_value_channel.hpp"
#include "softgrasp/ipc/shm_segment.hpp"
#include "stress_payload.hpp"

namespace softgrasp::ipc {
namespace {

using testing::advance_fake_clock;
using testing::fake_now_ns;
using ::testing::HasSubstr;
using testing::ScopedSegmentName;
using testing::StressPayload;

constexpr std::int64_t kMs = 1'000'000;

WriterOptions writer_options(const std::string& name) {
  WriterOptions o(name);
  o.clock = &fake_now_ns;
  return o;
}

ReaderOptions reader_options(const std::string& name, std::int64_t reattach_interval_ns = 0) {
  ReaderOptions o(name);
  o.clock = &fake_now_ns;
  o.stale_after_ns = 10 * kMs;
  o.reattach_interval_ns = reattach_interval_ns;
  return o;
}

StressPayload payload(std::uint64_t n) {
  StressPayload p;
  p.fill(n);
  return p;
}

TEST(LatestValue, AbsentUntilTheProducerStartsThenEmptyThenFresh) {
  ScopedSegmentName name("absent");
  LatestValueReader<StressPayload> reader(reader_options(name));
  EXPECT_EQ(reader.read().status, Status::kAbsent);
  EXPECT_EQ(reader.attach_state(), AttachState::kAbsent);

  LatestValueWriter<StressPayload> writer(writer_options(name));
  ReadInfo r = reader.read();
  EXPECT_EQ(r.status, Status::kEmpty);  // alive, nothing written yet
  EXPECT_FALSE(r.updated);

  writer.write(payload(7));
  r = reader.read();
  EXPECT_EQ(r.status, Status::kFresh);
  EXPECT_TRUE(r.updated);
  EXPECT_EQ(r.sequence, 1u);
  EXPECT_EQ(r.generation, 1u);
  EXPECT_EQ(r.write_time_ns, fake_now_ns());
  EXPECT_EQ(reader.value().counter, 7u);
  EXPECT_TRUE(reader.value().intact());
  EXPECT_EQ(reader.producer_pid(), getpid());
}

TEST(LatestValue, ReadReturnsTheNewestValueOnly) {
  ScopedSegmentName name("newest");
  LatestValueWriter<StressPayload> writer(writer_options(name));
  LatestValueReader<StressPayload> reader(reader_options(name));
  for (std::uint64_t n = 1; n <= 5; ++n) writer.write(payload(n * 10));
  const ReadInfo r = reader.read();
  EXPECT_EQ(r.status, Status::kFresh);
  EXPECT_EQ(r.sequence, 5u);
  EXPECT_EQ(reader.value().counter, 50u);
}

TEST(LatestValue, ReadIfNewCopiesOnlyWhenTheProducerWrote) {
  ScopedSegmentName name("ifnew");
  LatestValueWriter<StressPayload> writer(writer_options(name));
  LatestValueReader<StressPayload> reader(reader_options(name));
  writer.write(payload(1));
  EXPECT_TRUE(reader.read_if_new().updated);
  const ReadInfo again = reader.read_if_new();
  EXPECT_EQ(again.status, Status::kFresh);
  EXPECT_FALSE(again.updated);
  EXPECT_EQ(again.sequence, 1u);
  EXPECT_EQ(reader.value().counter, 1u);
  writer.write(payload(2));
  const ReadInfo next = reader.read_if_new();
  EXPECT_TRUE(next.updated);
  EXPECT_EQ(reader.value().counter, 2u);
}

TEST(LatestValue, StaleWhenTheHeartbeatIsOlderThanTheTimeout) {
  ScopedSegmentName name("stale");
  LatestValueWriter<StressPayload> writer(writer_options(name));
  LatestValueReader<StressPayload> reader(reader_options(name, 5 * kMs));
  writer.write(payload(1));
  advance_fake_clock(10 * kMs);  // exactly the timeout: still alive
  ReadInfo r = reader.read();
  EXPECT_EQ(r.status, Status::kFresh);
  EXPECT_EQ(r.heartbeat_age_ns, 10 * kMs);
  advance_fake_clock(1);
  r = reader.read();
  EXPECT_EQ(r.status, Status::kStale);
  EXPECT_TRUE(r.updated) << "the last consistent value is still delivered, marked stale";
  EXPECT_EQ(reader.value().counter, 1u);

  writer.heartbeat();  // alive again without a new value
  r = reader.read();
  EXPECT_EQ(r.status, Status::kFresh);
  EXPECT_EQ(r.heartbeat_age_ns, 0);
  EXPECT_EQ(reader.stats().stale, 1u);
}

TEST(LatestValue, CleanShutdownIsStaleAtOnce) {
  ScopedSegmentName name("closed");
  auto writer = std::make_unique<LatestValueWriter<StressPayload>>(writer_options(name));
  LatestValueReader<StressPayload> reader(reader_options(name, 1000 * kMs));
  writer->write(payload(1));
  EXPECT_EQ(reader.read().status, Status::kFresh);
  writer.reset();
  EXPECT_EQ(reader.read().status, Status::kStale);  // no need to wait for the timeout
  EXPECT_THAT(reader.status_message(), HasSubstr("closed"));
}

TEST(LatestValue, RestartedProducerIsPickedUpAtOnceViaSuperseded) {
  ScopedSegmentName name("restart");
  auto writer = std::make_unique<LatestValueWriter<StressPayload>>(writer_options(name));
  // A huge re-check interval: only the `superseded` flag can explain a switch.
  LatestValueReader<StressPayload> reader(reader_options(name, 3600'000 * kMs));
  writer->write(payload(1));
  EXPECT_EQ(reader.read().generation, 1u);

  writer.reset();
  EXPECT_EQ(reader.read().status, Status::kStale);
  writer = std::make_unique<LatestValueWriter<StressPayload>>(writer_options(name));
  EXPECT_EQ(writer->generation(), 2u);
  writer->write(payload(100));
  const ReadInfo r = reader.read();
  EXPECT_EQ(r.status, Status::kFresh);
  EXPECT_EQ(r.generation, 2u);
  EXPECT_EQ(r.sequence, 1u);  // sequences restart per generation
  EXPECT_EQ(reader.value().counter, 100u);
  EXPECT_EQ(reader.stats().attaches, 2u);
}

TEST(LatestValue, ReplacementWithoutSupersededIsFoundByTheStalenessRecheck) {
  ScopedSegmentName name("inode");
  auto old_writer = std::make_unique<LatestValueWriter<StressPayload>>(writer_options(name));
  LatestValueReader<StressPayload> reader(reader_options(name, 5 * kMs));
  old_writer->write(payload(1));
  ASSERT_EQ(reader.read().status, Status::kFresh);
  // The name disappears (as after a crash between unlink and re-create) and a
  // new producer creates a fresh segment without knowing the old one.
  unlink_segment(name);
  LatestValueWriter<StressPayload> new_writer(writer_options(name));
  EXPECT_EQ(new_writer.generation(), 1u);
  new_writer.write(payload(2));
  old_writer.reset();  // old producer gone: stale -> re-check finds the new inode
  advance_fake_clock(5 * kMs);
  const ReadInfo r = reader.read();
  EXPECT_EQ(r.status, Status::kFresh);
  EXPECT_EQ(reader.value().counter, 2u);
}

TEST(LatestValue, RemovedNameBecomesAbsentOnceTheProducerIsGone) {
  ScopedSegmentName name("removed");
  LatestValueReader<StressPayload> reader(reader_options(name));
  {
    WriterOptions o = writer_options(name);
    o.unlink_on_close = true;
    LatestValueWriter<StressPayload> writer(o);
    writer.write(payload(1));
    EXPECT_EQ(reader.read().status, Status::kFresh);
  }
  EXPECT_EQ(reader.read().status, Status::kAbsent);
}

TEST(LatestValue, SlotLeftMidWriteIsBusyWhileAliveThenTornAndNeverDelivered) {
  ScopedSegmentName name("torn");
  auto writer = std::make_unique<LatestValueWriter<StressPayload>>(writer_options(name));
  LatestValueReader<StressPayload> reader(reader_options(name));
  writer->write(payload(1));
  ASSERT_TRUE(reader.read().updated);

  writer->abandon_write_for_testing(payload(2), sizeof(StressPayload) / 2);
  ReadInfo r = reader.read();
  EXPECT_EQ(r.status, Status::kBusy);
  EXPECT_FALSE(r.updated);
  EXPECT_EQ(r.retries, 16u);  // every bounded attempt saw the odd sequence
  EXPECT_EQ(reader.value().counter, 1u) << "the torn attempt went to the spare buffer";
  EXPECT_TRUE(reader.value().intact());

  advance_fake_clock(11 * kMs);  // the "hung" producer's heartbeat goes stale
  r = reader.read();
  EXPECT_EQ(r.status, Status::kTorn);
  EXPECT_FALSE(r.updated);
  EXPECT_EQ(r.retries, 1u) << "a dead producer will not finish: one attempt";

  // Crash (lock released) and restart: picked up, fresh again.
  writer.reset();
  EXPECT_EQ(reader.read().status, Status::kTorn);
  LatestValueWriter<StressPayload> restarted(writer_options(name));
  restarted.write(payload(3));
  r = reader.read();
  EXPECT_EQ(r.status, Status::kFresh);
  EXPECT_EQ(r.generation, 2u);
  EXPECT_EQ(reader.value().counter, 3u);
}

TEST(LatestValue, WriteAfterAnAbandonedWriteKeepsTheSequenceMonotonic) {
  ScopedSegmentName name("resume");
  LatestValueWriter<StressPayload> writer(writer_options(name));
  LatestValueReader<StressPayload> reader(reader_options(name));
  writer.write(payload(1));
  ASSERT_EQ(reader.read().sequence, 1u);
  writer.abandon_write_for_testing(payload(2), 8);
  writer.write(payload(3));
  const ReadInfo r = reader.read();
  EXPECT_EQ(r.status, Status::kFresh);
  EXPECT_EQ(r.sequence, 3u);  // odd 3 (abandoned) -> 5 -> 6: count includes the abandoned write
  EXPECT_EQ(reader.value().counter, 3u);
}

TEST(LatestValue, SecondLiveProducerIsRefused) {
  ScopedSegmentName name("conflict");
  LatestValueWriter<StressPayload> first(writer_options(name));
  try {
    LatestValueWriter<StressPayload> second(writer_options(name));
    FAIL() << "expected ChannelConflictError";
  } catch (const ChannelConflictError& e) {
    EXPECT_THAT(e.what(), HasSubstr(name.str()));
    EXPECT_THAT(e.what(), HasSubstr("live producer (pid " + std::to_string(getpid()) + ")"));
  }
  // The first one is untouched.
  LatestValueReader<StressPayload> reader(reader_options(name));
  first.write(payload(1));
  EXPECT_EQ(reader.read().status, Status::kFresh);
}

TEST(LatestValue, HeaderCarriesProducerIdentity) {
  ScopedSegmentName name("header");
  LatestValueWriter<StressPayload> writer(writer_options(name));
  auto seg = ShmSegment::open(name.str().c_str(), ShmSegment::Access::kReadOnly);
  ASSERT_TRUE(seg && seg->map(kHeaderSize));
  const auto& h = *reinterpret_cast<const ChannelHeader*>(seg->data());
  EXPECT_EQ(h.magic, kChannelMagic);
  EXPECT_EQ(h.producer_pid, getpid());
  EXPECT_EQ(h.generation, 1u);
  EXPECT_EQ(h.payload_type_id, StressPayload::kTypeId);
  EXPECT_EQ(h.payload_size, sizeof(StressPayload));
  EXPECT_GT(h.producer_start_mono_ns, 0);
  EXPECT_STREQ(h.name, name.str().c_str());
}

TEST(LatestValue, SegmentIsMode0660WhateverTheUmask) {
  ScopedSegmentName name("mode");
  const mode_t saved = umask(077);
  LatestValueWriter<StressPayload> writer(writer_options(name));
  umask(saved);
  struct stat st {};
  ASSERT_EQ(stat(("/dev/shm" + name.str()).c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0660u);
}

TEST(LatestValue, GroupIsAppliedByNameOrNumber) {
  const group* g = getgrgid(getegid());
  ASSERT_NE(g, nullptr);
  for (const std::string& group : {std::string(g->gr_name), std::to_string(getegid())}) {
    ScopedSegmentName name("group");
    WriterOptions o = writer_options(name);
    o.group = group;
    LatestValueWriter<StressPayload> writer(o);
    struct stat st {};
    ASSERT_EQ(stat(("/dev/shm" + name.str()).c_str(), &st), 0);
    EXPECT_EQ(st.st_gid, getegid()) << group;
  }
}

TEST(LatestValue, UnknownGroupIsAConfigErrorNamingIt) {
  ScopedSegmentName name("nogroup");
  WriterOptions o = writer_options(name);
  o.group = "no-such-group-softgrasp";
  try {
    LatestValueWriter<StressPayload> writer(o);
    FAIL() << "expected core::InputError";
  } catch (const core::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("group 'no-such-group-softgrasp' does not exist"));
    EXPECT_THAT(e.what(), HasSubstr(name.str()));
  }
}

TEST(LatestValue, UnlinkOnCloseNeverRemovesASuccessorsSegment) {
  ScopedSegmentName name("successor");
  WriterOptions o = writer_options(name);
  o.unlink_on_close = true;
  auto first = std::make_unique<LatestValueWriter<StressPayload>>(o);
  unlink_segment(name);
  LatestValueWriter<StressPayload> second(writer_options(name));
  first.reset();  // must not unlink `second`'s segment
  EXPECT_TRUE(ShmSegment::open(name.str().c_str(), ShmSegment::Access::kReadOnly).has_value());
}

TEST(LatestValue, InvalidNameIsAConfigError) {
  EXPECT_THROW(LatestValueWriter<StressPayload>{WriterOptions("no-slash")}, core::InputError);
  EXPECT_THROW(LatestValueReader<StressPayload>{ReaderOptions("/a/b")}, core::InputError);
}

}  // namespace
}  // namespace softgrasp::ipc
