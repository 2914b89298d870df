#include <gtest/gtest.h>

#include "harness.hpp"
#include "softgrasp/canopen_sim/simulated_drive.hpp"

namespace softgrasp::canopen_sim {
namespace {

using test::bytes;
using test::Master;
using Bytes = std::vector<std::uint8_t>;
constexpr canopen::NodeId kNode = 2;

class Pdo : public test::BusTest<> {
 protected:
  void SetUp() override {
    DriveConfig c;
    c.node_id = kNode;
    c.heartbeat_ms = 0;
    c.initial_position = 0.1;  // 1000 counts
    boot(c);
  }
  std::uint32_t abort(std::uint16_t index, std::uint8_t sub, std::uint32_t value, int size) {
    return Master::abort_code(m_.write(kNode, index, sub, value, size));
  }
};

TEST_F(Pdo, DefaultMappingIsCiA402sPredefinedSet) {
  EXPECT_EQ(m_.read_value(kNode, 0x1600, 0), 1U);
  EXPECT_EQ(m_.read_value(kNode, 0x1600, 1), 0x60400010U);
  EXPECT_EQ(m_.read_value(kNode, 0x1601, 2), 0x60600008U);
  EXPECT_EQ(m_.read_value(kNode, 0x1A01, 1), 0x60410010U);
  EXPECT_EQ(m_.read_value(kNode, 0x1A01, 2), 0x60610008U);
  EXPECT_EQ(m_.read_value(kNode, 0x1800, 1), 0x182U);
  EXPECT_EQ(m_.read_value(kNode, 0x1800, 2), 0xFFU);
  // Event-driven TPDOs: sent on entering operational, then when their data changes.
  m_.nmt(canopen::NmtCommand::kStart, kNode);
  const auto frames = m_.take();
  ASSERT_EQ(frames.size(), 2U);
  EXPECT_EQ(frames[0].id, 0x182U);
  EXPECT_EQ(bytes(frames[0]), (Bytes{0x50, 0x02}));
  EXPECT_EQ(frames[1].id, 0x282U);
  EXPECT_EQ(bytes(frames[1]), (Bytes{0x50, 0x02, 0x00}));
  m_.run(10);
  EXPECT_TRUE(m_.take().empty());
  m_.send(0x202, {0x06, 0x00});  // RPDO1 (type 255): shutdown, at once
  const auto changed = m_.take();
  ASSERT_EQ(changed.size(), 2U);
  EXPECT_EQ(bytes(changed[0]), (Bytes{0x31, 0x02}));
}

TEST_F(Pdo, EventTimerAndInhibitTimeOfEventDrivenTpdos) {
  // TPDO1 (statusword, type 255): an event timer of 20 ms sends it unchanged.
  m_.write_ok(kNode, 0x1800, 5, 20, 2);
  m_.write_ok(kNode, 0x1801, 1, 0x80000282, 4);
  m_.nmt(canopen::NmtCommand::kStart, kNode);
  std::vector<std::int64_t> times;
  for (int k = 0; k < 100; ++k) {
    m_.run(1);
    for (const auto& f : m_.take(0x182)) times.push_back(f.time_ns);
  }
  ASSERT_EQ(times.size(), 6U);  // the one on entering operational, then every 20 ms
  for (std::size_t k = 1; k < times.size(); ++k) EXPECT_EQ(times[k] - times[k - 1], 20 * Master::kMs);
  // An inhibit time of 5 ms (50 × 100 us) holds a change back until it has passed.
  m_.write_ok(kNode, 0x1800, 1, 0x80000182, 4);
  m_.write_ok(kNode, 0x1800, 3, 50, 2);
  m_.write_ok(kNode, 0x1800, 5, 0, 2);
  m_.write_ok(kNode, 0x1800, 1, 0x182, 4);
  m_.run(10);  // well past the last PDO's inhibit time
  m_.take();
  m_.send(0x202, {0x06, 0x00});  // RPDO1: shutdown → statusword changes
  m_.send(0x202, {0x07, 0x00});  // switch on → changes again at once
  auto frames = m_.take(0x182);
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(bytes(frames[0]), (Bytes{0x31, 0x02}));
  m_.run(4);
  EXPECT_TRUE(m_.take(0x182).empty());
  m_.run(1);
  frames = m_.take(0x182);
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(bytes(frames[0]), (Bytes{0x33, 0x02}));
}

TEST_F(Pdo, MappingChangesOnlyByTheProcedureOfCiA301) {
  // The PDO is valid: its mapping is fixed.
  EXPECT_EQ(abort(0x1A00, 0, 0, 1), 0x06010000U);
  EXPECT_EQ(abort(0x1A00, 1, 0x60640020, 4), 0x06010000U);
  // A valid PDO keeps its COB-ID; restricted COB-IDs and reserved types are refused.
  EXPECT_EQ(abort(0x1800, 1, 0x183, 4), 0x06090030U);
  EXPECT_EQ(abort(0x1800, 2, 241, 1), 0x06090030U);
  EXPECT_EQ(abort(0x1800, 1, 0x20000182, 4), 0x06090030U);  // 29-bit identifier
  m_.write_ok(kNode, 0x1800, 1, 0x80000182, 4);
  EXPECT_EQ(abort(0x1800, 1, 0x702, 4), 0x06090030U);
  // Entries change only while sub 0 is 0.
  EXPECT_EQ(abort(0x1A00, 1, 0x60640020, 4), 0x06040043U);
  m_.write_ok(kNode, 0x1A00, 0, 0, 1);
  EXPECT_EQ(abort(0x1A00, 1, 0x12340010, 4), 0x06020000U);  // no such object
  EXPECT_EQ(abort(0x1A00, 1, 0x60400010, 4), 0x06040041U);  // controlword: receive only
  EXPECT_EQ(abort(0x1A00, 1, 0x60410020, 4), 0x06040041U);  // not the object's length
  EXPECT_EQ(abort(0x1A00, 1, 0x60650020, 4), 0x06040041U);  // not mappable
  EXPECT_EQ(abort(0x1600, 1, 0x60410010, 4), 0x06010000U);  // RPDO1 still valid
  m_.write_ok(kNode, 0x1A00, 1, 0x60410010, 4);
  m_.write_ok(kNode, 0x1A00, 2, 0x60640020, 4);
  m_.write_ok(kNode, 0x1A00, 3, 0x606C0020, 4);
  EXPECT_EQ(abort(0x1A00, 0, 3, 1), 0x06040042U);  // 80 bits
  EXPECT_EQ(abort(0x1A00, 0, 9, 1), 0x06040042U);
  EXPECT_EQ(abort(0x1A00, 0, 4, 1), 0x06040041U);  // sub 4 is empty
  m_.write_ok(kNode, 0x1A00, 0, 2, 1);
  m_.write_ok(kNode, 0x1800, 2, 1, 1);
  m_.write_ok(kNode, 0x1800, 1, 0x182, 4);
  EXPECT_EQ(m_.read_value(kNode, 0x1A00, 0), 2U);
  // RPDO side: only receive objects.
  m_.write_ok(kNode, 0x1400, 1, 0x80000202, 4);
  m_.write_ok(kNode, 0x1600, 0, 0, 1);
  EXPECT_EQ(abort(0x1600, 1, 0x60410010, 4), 0x06040041U);
  m_.write_ok(kNode, 0x1600, 1, 0x607A0020, 4);
}

TEST_F(Pdo, SynchronousPdosActAndAnswerAtTheSync) {
  m_.configure_cyclic_pdos(kNode);
  // Not operational: SYNC and RPDOs are ignored.
  m_.sync();
  m_.rpdo1(kNode, 0x06, 1000);
  m_.sync();
  EXPECT_TRUE(m_.take().empty());
  EXPECT_EQ(drive_->snapshot().drive, canopen::DriveState::kSwitchOnDisabled);

  m_.nmt(canopen::NmtCommand::kStart, kNode);
  EXPECT_TRUE(m_.take().empty());  // synchronous TPDOs wait for a SYNC
  m_.sync();
  auto frames = m_.take();
  ASSERT_EQ(frames.size(), 2U);
  EXPECT_EQ(frames[0].id, 0x182U);
  EXPECT_EQ(bytes(frames[0]), (Bytes{0x50, 0x02, 0xE8, 0x03, 0x00, 0x00}));
  EXPECT_EQ(frames[1].id, 0x282U);
  EXPECT_EQ(bytes(frames[1]), (Bytes{0, 0, 0, 0, 0, 0, 0, 0}));

  // An RPDO between SYNCs waits for the next SYNC ...
  m_.rpdo1(kNode, 0x06, 1000);
  m_.run(0.5);
  EXPECT_EQ(drive_->snapshot().drive, canopen::DriveState::kSwitchOnDisabled);
  EXPECT_TRUE(m_.take().empty());
  // ... where the TPDO shows the inputs sampled at the SYNC, before the new controlword acts.
  m_.sync();
  frames = m_.take();
  ASSERT_EQ(frames.size(), 2U);
  EXPECT_EQ(bytes(frames[0]), (Bytes{0x50, 0x02, 0xE8, 0x03, 0x00, 0x00}));
  EXPECT_EQ(drive_->snapshot().drive, canopen::DriveState::kReadyToSwitchOn);
  m_.sync();
  frames = m_.take();
  ASSERT_EQ(frames.size(), 2U);
  EXPECT_EQ(bytes(frames[0]), (Bytes{0x31, 0x02, 0xE8, 0x03, 0x00, 0x00}));

  // Type 3: every third SYNC.
  m_.write_ok(kNode, 0x1801, 2, 3, 1);
  int tpdo2 = 0;
  for (int i = 0; i < 9; ++i) {
    m_.sync();
    for (const auto& f : m_.take()) tpdo2 += f.id == 0x282U ? 1 : 0;
  }
  EXPECT_EQ(tpdo2, 3);
  // A short RPDO (less than its mapping) is not used.
  m_.send(0x202, {0x07, 0x00});
  m_.sync();
  m_.sync();
  EXPECT_EQ(drive_->snapshot().drive, canopen::DriveState::kReadyToSwitchOn);
}

}  // namespace
}  // namespace softgrasp::canopen_sim
