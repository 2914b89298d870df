// A reader refuses any segment whose header does not match its payload
// type, names the field with expected and found values, and picks up a
// compatible producer later without being re-created.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "ipc_test_support.hpp"
#include "softgrasp/ipc/latest_value_channel.hpp"
#include "softgrasp/ipc/ring_channel.hpp"
#include "softgrasp/ipc/shm_segment.hpp"
#include "stress_payload.hpp"

namespace softgrasp::ipc {
namespace {

using ::testing::HasSubstr;
using testing::OtherPayload;
using testing::ScopedSegmentName;
using testing::StressPayload;
using testing::StressPayloadResized;
using testing::StressPayloadV2;

// Same id, version and size as StressPayload; only the alignment differs.
struct alignas(16) StressPayloadAligned16 {
  static constexpr std::uint32_t kTypeId = StressPayload::kTypeId;
  static constexpr std::uint32_t kLayoutVersion = StressPayload::kLayoutVersion;
  std::array<std::uint64_t, 256> words{};
};
static_assert(sizeof(StressPayloadAligned16) == sizeof(StressPayload));

ReaderOptions reader_options(const std::string& name) {
  ReaderOptions o(name);
  o.reattach_interval_ns = 0;
  return o;
}

template <class Writer>
void expect_incompatible(const std::string& name, HeaderField field, const std::string& message) {
  Writer writer{WriterOptions(name)};
  LatestValueReader<StressPayload> reader(reader_options(name));
  const ReadInfo r = reader.read();
  EXPECT_EQ(r.status, Status::kIncompatible);
  EXPECT_FALSE(r.updated);
  ASSERT_TRUE(reader.incompatibility().has_value());
  EXPECT_EQ(reader.incompatibility()->field, field);
  EXPECT_EQ(describe(*reader.incompatibility()), message);
  EXPECT_THAT(reader.status_message(), HasSubstr("incompatible: " + message));
  EXPECT_THAT(reader.status_message(), HasSubstr(name));
}

TEST(Incompatible, PayloadTypeId) {
  ScopedSegmentName name("typeid");
  expect_incompatible<LatestValueWriter<OtherPayload>>(
      name, HeaderField::kPayloadTypeId, "payload_type_id: expected 0x5347f001, found 0x5347f002");
}

TEST(Incompatible, PayloadLayoutVersion) {
  ScopedSegmentName name("version");
  expect_incompatible<LatestValueWriter<StressPayloadV2>>(name, HeaderField::kPayloadLayoutVersion,
                                                          "payload_layout_version: expected 1, found 2");
}

TEST(Incompatible, PayloadSizeCatchesAForgottenVersionBump) {
  ScopedSegmentName name("size");
  expect_incompatible<LatestValueWriter<StressPayloadResized>>(name, HeaderField::kPayloadSize,
                                                               "payload_size: expected 2048, found 1024");
}

TEST(Incompatible, PayloadAlignment) {
  ScopedSegmentName name("align");
  expect_incompatible<LatestValueWriter<StressPayloadAligned16>>(name, HeaderField::kPayloadAlign,
                                                                 "payload_align: expected 8, found 16");
}

TEST(Incompatible, ChannelKind) {
  ScopedSegmentName name("kind");
  expect_incompatible<RingWriter<StressPayload>>(name, HeaderField::kKind, "kind: expected 1, found 2");
}

// Corrupts one identity field of a live segment in place, then attaches.
template <class Field>
void poke_and_expect(const std::string& name, Field ChannelHeader::*field, Field value,
                     HeaderField expected_field) {
  LatestValueWriter<StressPayload> writer{WriterOptions(name)};
  auto seg = ShmSegment::open(name.c_str(), ShmSegment::Access::kReadWrite);
  ASSERT_TRUE(seg && seg->map(kHeaderSize));
  reinterpret_cast<ChannelHeader*>(seg->data())->*field = value;
  LatestValueReader<StressPayload> reader(reader_options(name));
  EXPECT_EQ(reader.read().status, Status::kIncompatible);
  ASSERT_TRUE(reader.incompatibility().has_value());
  EXPECT_EQ(reader.incompatibility()->field, expected_field);
  EXPECT_EQ(reader.incompatibility()->found, static_cast<std::uint64_t>(value));
}

TEST(Incompatible, Magic) {
  ScopedSegmentName name("magic");
  poke_and_expect<std::uint64_t>(name, &ChannelHeader::magic, 0x0123456789ULL, HeaderField::kMagic);
}

TEST(Incompatible, HeaderVersion) {
  ScopedSegmentName name("hdrver");
  poke_and_expect<std::uint32_t>(name, &ChannelHeader::header_version, 7, HeaderField::kHeaderVersion);
}

TEST(Incompatible, SegmentSize) {
  ScopedSegmentName name("segsize");
  poke_and_expect<std::uint64_t>(name, &ChannelHeader::segment_size, 999, HeaderField::kSegmentSize);
}

TEST(Incompatible, ThenACompatibleProducerIsPickedUpWithoutRecreatingTheReader) {
  ScopedSegmentName name("upgrade");
  LatestValueReader<StressPayload> reader(reader_options(name));
  {
    LatestValueWriter<StressPayloadV2> wrong{WriterOptions(name)};
    EXPECT_EQ(reader.read().status, Status::kIncompatible);
    EXPECT_EQ(reader.read().status, Status::kIncompatible);  // same segment: not re-mapped
  }
  LatestValueWriter<StressPayload> right{WriterOptions(name)};
  StressPayload p;
  p.fill(5);
  right.write(p);
  const ReadInfo r = reader.read();
  EXPECT_EQ(r.status, Status::kFresh);
  EXPECT_EQ(reader.value().counter, 5u);
  EXPECT_FALSE(reader.incompatibility().has_value());
}

TEST(Incompatible, SegmentStillBeingInitialisedCountsAsAbsent) {
  ScopedSegmentName name("init");
  auto raw = ShmSegment::create_exclusive(name.str().c_str(), 0600);
  ASSERT_TRUE(raw.has_value());
  LatestValueReader<StressPayload> reader(reader_options(name));
  EXPECT_EQ(reader.read().status, Status::kAbsent);  // size 0
  ASSERT_TRUE(raw->resize(kHeaderSize + 4096));
  EXPECT_EQ(reader.read().status, Status::kAbsent);  // magic still 0
}

}  // namespace
}  // namespace softgrasp::ipc
