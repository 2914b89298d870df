#include <gtest/gtest.h>

#include <string>

#include "harness.hpp"
#include "softgrasp/canopen_sim/simulated_drive.hpp"

namespace softgrasp::canopen_sim {
namespace {

using test::bytes;
using test::Master;
using Bytes = std::vector<std::uint8_t>;
constexpr canopen::NodeId kNode = 5;

class Sdo : public test::BusTest<> {
 protected:
  void SetUp() override {
    DriveConfig c;
    c.node_id = kNode;
    boot(c);
  }

  /// Segmented upload of `index`/`sub`: the bytes, checking each frame's toggle and flags.
  std::string upload_segmented(std::uint16_t index, std::uint8_t sub) {
    const auto init = m_.sdo(kNode, {0x40, Master::lo(index), Master::hi(index), sub, 0, 0, 0, 0});
    EXPECT_EQ(init.data[0], 0x41);
    const std::size_t size = init.data[4] | init.data[5] << 8;
    std::string out;
    std::uint8_t toggle = 0;
    for (;;) {
      const auto seg = m_.sdo(kNode, {static_cast<std::uint8_t>(0x60 | toggle), 0, 0, 0, 0, 0, 0, 0});
      EXPECT_EQ(seg.data[0] & 0xE0, 0x00);
      EXPECT_EQ(seg.data[0] & 0x10, toggle);
      const std::size_t n = 7U - ((seg.data[0] >> 1) & 0x7);
      out.append(reinterpret_cast<const char*>(&seg.data[1]), n);
      toggle ^= 0x10;
      if ((seg.data[0] & 0x01) != 0 || out.size() > 200) break;
    }
    EXPECT_EQ(out.size(), size);
    return out;
  }
};

TEST_F(Sdo, ExpeditedUploadsCarryTheSizeInTheCommandByte) {
  EXPECT_EQ(bytes(m_.read(kNode, 0x1000, 0)), (Bytes{0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00}));
  EXPECT_EQ(bytes(m_.read(kNode, 0x1001, 0)), (Bytes{0x4F, 0x01, 0x10, 0x00, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(bytes(m_.read(kNode, 0x1017, 0)), (Bytes{0x4B, 0x17, 0x10, 0x00, 100, 0x00, 0x00, 0x00}));
  EXPECT_EQ(bytes(m_.read(kNode, 0x1018, 0)), (Bytes{0x4F, 0x18, 0x10, 0x00, 0x04, 0x00, 0x00, 0x00}));
  EXPECT_EQ(bytes(m_.read(kNode, 0x6041, 0)), (Bytes{0x4B, 0x41, 0x60, 0x00, 0x50, 0x02, 0x00, 0x00}));
  EXPECT_EQ(bytes(m_.read(kNode, 0x1A00, 1)), (Bytes{0x43, 0x00, 0x1A, 0x01, 0x10, 0x00, 0x41, 0x60}));
}

TEST_F(Sdo, SegmentedUploadOfTheDeviceName) {
  EXPECT_EQ(upload_segmented(0x1008, 0), "softgrasp simulated CiA 402 servo");
  // The initiate answer announces the size; the last segment says how many bytes it holds.
  const auto init = m_.sdo(kNode, {0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0});
  EXPECT_EQ(bytes(init), (Bytes{0x41, 0x08, 0x10, 0x00, 33, 0, 0, 0}));
  const auto first = m_.sdo(kNode, {0x60, 0, 0, 0, 0, 0, 0, 0});
  EXPECT_EQ(bytes(first), (Bytes{0x00, 's', 'o', 'f', 't', 'g', 'r', 'a'}));
  // Repeating the toggle is a protocol error.
  const auto wrong = m_.sdo(kNode, {0x60, 0, 0, 0, 0, 0, 0, 0});
  EXPECT_EQ(bytes(wrong), (Bytes{0x80, 0x08, 0x10, 0x00, 0x00, 0x00, 0x03, 0x05}));
}

TEST_F(Sdo, ExpeditedDownloadChecksTheSize) {
  EXPECT_EQ(bytes(m_.write(kNode, 0x6065, 0, 1234, 4)), (Bytes{0x60, 0x65, 0x60, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(m_.read_value(kNode, 0x6065, 0), 1234U);
  EXPECT_EQ(Master::abort_code(m_.write(kNode, 0x6066, 0, 10, 4)), 0x06070012U);  // 4 bytes into UNSIGNED16
  EXPECT_EQ(Master::abort_code(m_.write(kNode, 0x6066, 0, 10, 1)), 0x06070013U);  // 1 byte into UNSIGNED16
  EXPECT_EQ(m_.read_value(kNode, 0x6066, 0), 50U);
  // Size not indicated (0x22): the object's size is taken.
  EXPECT_EQ(m_.sdo(kNode, {0x22, 0x66, 0x60, 0x00, 0x2A, 0x00, 0xFF, 0xFF}).data[0], 0x60);
  EXPECT_EQ(m_.read_value(kNode, 0x6066, 0), 42U);
}

TEST_F(Sdo, SegmentedDownloadIntoTheTestDomainAndBack) {
  const std::string text = "twenty-one bytes long";
  ASSERT_EQ(text.size(), 21U);
  EXPECT_EQ(bytes(m_.sdo(kNode, {0x21, 0x00, 0x20, 0x00, 21, 0, 0, 0})),
            (Bytes{0x60, 0x00, 0x20, 0x00, 0, 0, 0, 0}));
  std::uint8_t toggle = 0;
  for (std::size_t offset = 0; offset < text.size(); offset += 7) {
    const bool last = offset + 7 >= text.size();
    can::CanFrame seg = can::make_frame(canopen::cob::sdo_request(kNode), {});
    seg.dlc = 8;
    seg.data[0] = static_cast<std::uint8_t>(toggle | (last ? 0x01 : 0x00));
    for (std::size_t i = 0; i < 7; ++i) seg.data[1 + i] = static_cast<std::uint8_t>(text[offset + i]);
    m_.take();
    m_.send(seg);
    const auto answer = m_.take(canopen::cob::sdo_response(kNode));
    ASSERT_EQ(answer.size(), 1U);
    EXPECT_EQ(bytes(answer[0]), (Bytes{static_cast<std::uint8_t>(0x20 | toggle), 0, 0, 0, 0, 0, 0, 0}));
    toggle ^= 0x10;
  }
  EXPECT_EQ(upload_segmented(0x2000, 0), text);
}

TEST_F(Sdo, AVariableLengthObjectEmptyAndExpedited) {
  // Empty: a segmented upload of 0 bytes, one last segment holding none.
  EXPECT_EQ(bytes(m_.read(kNode, 0x2000, 0)), (Bytes{0x41, 0x00, 0x20, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(bytes(m_.sdo(kNode, {0x60, 0, 0, 0, 0, 0, 0, 0})), (Bytes{0x0F, 0, 0, 0, 0, 0, 0, 0}));
  // Three bytes by expedited download come back by expedited upload.
  EXPECT_EQ(m_.sdo(kNode, {0x27, 0x00, 0x20, 0x00, 'a', 'b', 'c', 'x'}).data[0], 0x60);
  EXPECT_EQ(bytes(m_.read(kNode, 0x2000, 0)), (Bytes{0x47, 0x00, 0x20, 0x00, 'a', 'b', 'c', 0}));
}

TEST_F(Sdo, SegmentedDownloadErrors) {
  // More than the object holds.
  EXPECT_EQ(Master::abort_code(m_.sdo(kNode, {0x21, 0x00, 0x20, 0x00, 100, 0, 0, 0})), 0x06070012U);
  // A fixed-size object announced with the wrong size.
  EXPECT_EQ(Master::abort_code(m_.sdo(kNode, {0x21, 0x65, 0x60, 0x00, 2, 0, 0, 0})), 0x06070013U);
  EXPECT_EQ(Master::abort_code(m_.sdo(kNode, {0x21, 0x65, 0x60, 0x00, 8, 0, 0, 0})), 0x06070012U);
  // Toggle not alternated.
  EXPECT_EQ(m_.sdo(kNode, {0x21, 0x00, 0x20, 0x00, 14, 0, 0, 0}).data[0], 0x60);
  EXPECT_EQ(m_.sdo(kNode, {0x00, 1, 2, 3, 4, 5, 6, 7}).data[0], 0x20);
  EXPECT_EQ(bytes(m_.sdo(kNode, {0x00, 1, 2, 3, 4, 5, 6, 7})),
            (Bytes{0x80, 0x00, 0x20, 0x00, 0x00, 0x00, 0x03, 0x05}));
  // Fewer bytes than announced: the last segment does not match.
  EXPECT_EQ(m_.sdo(kNode, {0x21, 0x00, 0x20, 0x00, 14, 0, 0, 0}).data[0], 0x60);
  EXPECT_EQ(Master::abort_code(m_.sdo(kNode, {0x0B, 1, 2, 3, 4, 0, 0, 0})), 0x06070010U);  // 3 bytes, last
  // More bytes than announced.
  EXPECT_EQ(m_.sdo(kNode, {0x21, 0x00, 0x20, 0x00, 5, 0, 0, 0}).data[0], 0x60);
  EXPECT_EQ(Master::abort_code(m_.sdo(kNode, {0x01, 1, 2, 3, 4, 5, 6, 7})), 0x06070012U);
  // A segment with no transfer in progress.
  EXPECT_EQ(bytes(m_.sdo(kNode, {0x00, 1, 2, 3, 4, 5, 6, 7})),
            (Bytes{0x80, 0x00, 0x00, 0x00, 0x01, 0x00, 0x04, 0x05}));
  EXPECT_EQ(Master::abort_code(m_.sdo(kNode, {0x60, 0, 0, 0, 0, 0, 0, 0})), 0x05040001U);
}

TEST_F(Sdo, AClientAbortEndsTheTransferWithoutAnAnswer) {
  EXPECT_EQ(m_.sdo(kNode, {0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}).data[0], 0x41);
  m_.send(
      can::make_frame(canopen::cob::sdo_request(kNode), {0x80, 0x08, 0x10, 0x00, 0x00, 0x00, 0x04, 0x05}));
  EXPECT_TRUE(m_.take(canopen::cob::sdo_response(kNode)).empty());
  EXPECT_EQ(Master::abort_code(m_.sdo(kNode, {0x60, 0, 0, 0, 0, 0, 0, 0})), 0x05040001U);
}

TEST_F(Sdo, AStalledSegmentedTransferTimesOut) {
  EXPECT_EQ(m_.sdo(kNode, {0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}).data[0], 0x41);
  m_.run(900);
  EXPECT_TRUE(m_.take(canopen::cob::sdo_response(kNode)).empty());
  m_.run(200);
  const auto abort = m_.take(canopen::cob::sdo_response(kNode));
  ASSERT_EQ(abort.size(), 1U);
  EXPECT_EQ(bytes(abort[0]), (Bytes{0x80, 0x08, 0x10, 0x00, 0x00, 0x00, 0x04, 0x05}));
}

TEST_F(Sdo, AbortCodesOfTheSpecification) {
  EXPECT_EQ(bytes(m_.read(kNode, 0x2345, 0)), (Bytes{0x80, 0x45, 0x23, 0x00, 0x00, 0x00, 0x02, 0x06}));
  EXPECT_EQ(Master::abort_code(m_.read(kNode, 0x1018, 5)), 0x06090011U);
  EXPECT_EQ(Master::abort_code(m_.write(kNode, 0x1000, 0, 1, 4)), 0x06010002U);
  EXPECT_EQ(Master::abort_code(m_.write(kNode, 0x6064, 0, 1, 4)), 0x06010002U);
  EXPECT_EQ(Master::abort_code(m_.read(kNode, 0x2001, 0)), 0x06010001U);
  m_.write_ok(kNode, 0x2001, 0, 7, 4);
  // Block download (ccs 6) and upload (ccs 5) are not offered; ccs 7 does not exist.
  EXPECT_EQ(bytes(m_.sdo(kNode, {0xC2, 0x00, 0x20, 0x00, 0, 0, 0, 0})),
            (Bytes{0x80, 0x00, 0x20, 0x00, 0x01, 0x00, 0x04, 0x05}));
  EXPECT_EQ(Master::abort_code(m_.sdo(kNode, {0xA0, 0x08, 0x10, 0x00, 0, 0, 0, 0})), 0x05040001U);
  EXPECT_EQ(Master::abort_code(m_.sdo(kNode, {0xE0, 0x08, 0x10, 0x00, 0, 0, 0, 0})), 0x05040001U);
  // Values the drive does not take.
  EXPECT_EQ(Master::abort_code(m_.write(kNode, 0x6060, 0, 3, 1)), 0x06090030U);  // profile velocity mode
  EXPECT_EQ(Master::abort_code(m_.write(kNode, 0x605A, 0, 9, 2)), 0x06090030U);
  EXPECT_EQ(Master::abort_code(m_.write(kNode, 0x6083, 0, 0, 4)), 0x06090030U);
  m_.write_ok(kNode, 0x6060, 0, 8, 1);
  EXPECT_EQ(m_.read_value(kNode, 0x6061, 0), 8U);
  m_.write_ok(kNode, 0x6060, 0, 1, 1);
  EXPECT_EQ(m_.read_value(kNode, 0x6061, 0), 1U);
}

TEST_F(Sdo, EveryObjectOfTheDictionaryAnswers) {
  const std::pair<std::uint16_t, std::uint8_t> objects[] = {
      {0x1000, 0}, {0x1001, 0}, {0x1017, 0}, {0x1018, 1}, {0x1018, 2}, {0x1018, 3}, {0x1018, 4}, {0x1400, 1},
      {0x1400, 2}, {0x1401, 1}, {0x1600, 0}, {0x1601, 1}, {0x1800, 1}, {0x1801, 2}, {0x1A00, 0}, {0x1A01, 2},
      {0x603F, 0}, {0x6040, 0}, {0x6041, 0}, {0x605A, 0}, {0x6060, 0}, {0x6061, 0}, {0x6064, 0}, {0x6065, 0},
      {0x6066, 0}, {0x606C, 0}, {0x607A, 0}, {0x6081, 0}, {0x6083, 0}, {0x6085, 0}, {0x608F, 1}, {0x608F, 2},
      {0x6091, 1}, {0x6091, 2}, {0x6092, 1}, {0x6092, 2}, {0x60F4, 0}, {0x6078, 0}};
  for (const auto& [index, sub] : objects) {
    EXPECT_EQ(m_.read(kNode, index, sub).data[0] & 0xF3, 0x43) << std::hex << index << " sub " << int{sub};
  }
  EXPECT_EQ(m_.read_value(kNode, 0x1401, 1), 0x305U);
  EXPECT_EQ(m_.read_value(kNode, 0x1801, 1), 0x285U);
}

}  // namespace
}  // namespace softgrasp::canopen_sim
