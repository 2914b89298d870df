#include "softgrasp/ipc/channel_header.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "softgrasp/ipc/seqlock_slot.hpp"
#include "softgrasp/ipc/spsc_ring.hpp"

namespace softgrasp::ipc {
namespace {

ExpectedLayout latest_layout() { return ExpectedLayout{ChannelKind::kLatestValue, 0x10, 3, 100, 8}; }

// A header as a producer of latest_layout() would publish it.
ChannelHeader good_header() {
  ChannelHeader h;
  std::memset(&h, 0, sizeof h);
  h.magic = kChannelMagic;
  h.header_version = kChannelHeaderVersion;
  h.kind = static_cast<std::uint32_t>(ChannelKind::kLatestValue);
  h.payload_type_id = 0x10;
  h.payload_layout_version = 3;
  h.payload_size = 100;
  h.payload_align = 8;
  h.ring_capacity = 0;
  h.region_offset = kHeaderSize;
  h.segment_size = kHeaderSize + SeqlockLayout::region_size(100);
  return h;
}

TEST(ChannelHeader, GoodHeaderPasses) {
  const ChannelHeader h = good_header();
  EXPECT_FALSE(check_header(h, latest_layout(), h.segment_size).has_value());
}

TEST(ChannelHeader, MagicBytesSpellSgipchdr) {
  char bytes[8];
  std::memcpy(bytes, &kChannelMagic, 8);
  EXPECT_EQ(std::string(bytes, 8), "SGIPCHDR");
}

struct FieldCase {
  HeaderField field;
  void (*corrupt)(ChannelHeader&);
  std::uint64_t expected;
  std::uint64_t found;
  const char* message;
};

class ChannelHeaderField : public ::testing::TestWithParam<FieldCase> {};

TEST_P(ChannelHeaderField, EachMismatchNamesTheFieldWithExpectedAndFound) {
  const FieldCase& c = GetParam();
  ChannelHeader h = good_header();
  c.corrupt(h);
  const auto bad = check_header(h, latest_layout(), 1 << 20);
  ASSERT_TRUE(bad.has_value());
  EXPECT_EQ(bad->field, c.field);
  EXPECT_EQ(bad->expected, c.expected);
  EXPECT_EQ(bad->found, c.found);
  EXPECT_EQ(describe(*bad), c.message);
}

INSTANTIATE_TEST_SUITE_P(
    AllFields, ChannelHeaderField,
    ::testing::Values(FieldCase{HeaderField::kMagic, [](ChannelHeader& h) { h.magic = 0x1234; },
                                kChannelMagic, 0x1234, "magic: expected 0x5244484350494753, found 0x1234"},
                      FieldCase{HeaderField::kHeaderVersion, [](ChannelHeader& h) { h.header_version = 2; },
                                1, 2, "header_version: expected 1, found 2"},
                      FieldCase{HeaderField::kKind, [](ChannelHeader& h) { h.kind = 2; }, 1, 2,
                                "kind: expected 1, found 2"},
                      FieldCase{HeaderField::kPayloadTypeId,
                                [](ChannelHeader& h) { h.payload_type_id = 0x11; }, 0x10, 0x11,
                                "payload_type_id: expected 0x10, found 0x11"},
                      FieldCase{HeaderField::kPayloadLayoutVersion,
                                [](ChannelHeader& h) { h.payload_layout_version = 4; }, 3, 4,
                                "payload_layout_version: expected 3, found 4"},
                      FieldCase{HeaderField::kPayloadSize, [](ChannelHeader& h) { h.payload_size = 96; }, 100,
                                96, "payload_size: expected 100, found 96"},
                      FieldCase{HeaderField::kPayloadAlign, [](ChannelHeader& h) { h.payload_align = 4; }, 8,
                                4, "payload_align: expected 8, found 4"},
                      FieldCase{HeaderField::kRingCapacity, [](ChannelHeader& h) { h.ring_capacity = 8; }, 0,
                                8, "ring_capacity: expected 0, found 8"},
                      FieldCase{HeaderField::kRegionOffset, [](ChannelHeader& h) { h.region_offset = 512; },
                                kHeaderSize, 512, "region_offset: expected 256, found 512"},
                      FieldCase{HeaderField::kSegmentSize, [](ChannelHeader& h) { h.segment_size = 4096; },
                                kHeaderSize + SeqlockLayout::region_size(100), 4096,
                                "segment_size: expected 448, found 4096"}));

TEST(ChannelHeader, FileShorterThanTheDeclaredSegmentIsRejected) {
  const ChannelHeader h = good_header();
  const auto bad = check_header(h, latest_layout(), h.segment_size - 1);
  ASSERT_TRUE(bad.has_value());
  EXPECT_EQ(bad->field, HeaderField::kSegmentSize);
  EXPECT_EQ(bad->found, h.segment_size - 1);
}

TEST(ChannelHeader, RingCapacityMustBeAPowerOfTwo) {
  ChannelHeader h = good_header();
  h.kind = static_cast<std::uint32_t>(ChannelKind::kSpscRing);
  h.ring_capacity = 48;
  ExpectedLayout e = latest_layout();
  e.kind = ChannelKind::kSpscRing;
  const auto bad = check_header(h, e, 1 << 20);
  ASSERT_TRUE(bad.has_value());
  EXPECT_EQ(bad->field, HeaderField::kRingCapacity);
  EXPECT_EQ(bad->found, 48u);

  h.ring_capacity = 64;
  h.segment_size = kHeaderSize + RingLayout::region_size(64, 100, 8);
  EXPECT_FALSE(check_header(h, e, h.segment_size).has_value());
}

TEST(ChannelHeader, RegionLayoutsKeepPayloadsOnTheirOwnCacheLines) {
  EXPECT_EQ(SeqlockLayout::kPayloadOffset % 64, 0u);
  EXPECT_EQ(SeqlockLayout::region_size(1), 128u);
  EXPECT_EQ(RingLayout::entry_payload_offset(8), 16u);
  EXPECT_EQ(RingLayout::entry_payload_offset(32), 32u);
  EXPECT_EQ(RingLayout::entry_stride(80, 8), 128u);
  EXPECT_EQ(RingLayout::region_size(4, 80, 8), 128u + 4 * 128u);
  EXPECT_TRUE(RingLayout::valid_capacity(1));
  EXPECT_TRUE(RingLayout::valid_capacity(65536));
  EXPECT_FALSE(RingLayout::valid_capacity(0));
  EXPECT_FALSE(RingLayout::valid_capacity(3));
  EXPECT_FALSE(RingLayout::valid_capacity(131072));
}

}  // namespace
}  // namespace softgrasp::ipc
