#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "harness.hpp"
#include "softgrasp/canopen_sim/simulated_drive.hpp"

namespace softgrasp::canopen_sim {
namespace {

using canopen::DriveState;
using test::bytes;
using test::Master;
using Bytes = std::vector<std::uint8_t>;
constexpr canopen::NodeId kNode = 6;
// 10000 counts/rad, 2 rad/s, 20 rad/s²: the limits in counts.
constexpr double kMaxVelocity = 20000.0;       // [counts/s]
constexpr double kMaxAcceleration = 200000.0;  // [counts/s²]

struct Sample {
  std::uint16_t statusword = 0;
  std::int32_t position = 0;
  std::int32_t velocity = 0;
  std::int16_t current = 0;
  std::uint16_t error_code = 0;
  bool emcy = false;
  std::vector<std::uint8_t> emcy_bytes;
};

class Motion : public test::BusTest<> {
 protected:
  void SetUp() override {
    DriveConfig c;
    c.node_id = kNode;
    c.heartbeat_ms = 0;
    c.counts_per_unit = 10000.0;
    c.max_velocity = 2.0;
    c.max_acceleration = 20.0;
    c.lag_time_constant = 0.005;
    boot(c);
    m_.configure_cyclic_pdos(kNode);
    m_.nmt(canopen::NmtCommand::kStart, kNode);
    m_.take();
  }

  /// One 1 ms cycle: SYNC, read TPDO1/TPDO2 (and any EMCY), send RPDO1.
  Sample cycle(std::uint16_t controlword, std::int32_t target) {
    m_.take();
    m_.sync();
    Sample s;
    for (const auto& f : m_.take()) {
      if (f.id == 0x080U + kNode) {
        s.emcy = true;
        s.emcy_bytes = bytes(f);
      }
      if (f.id == 0x180U + kNode) {
        s.statusword = static_cast<std::uint16_t>(f.data[0] | f.data[1] << 8);
        s.position = static_cast<std::int32_t>(f.data[2] | f.data[3] << 8 | f.data[4] << 16 |
                                               static_cast<std::uint32_t>(f.data[5]) << 24);
      } else if (f.id == 0x280U + kNode) {
        s.velocity = static_cast<std::int32_t>(f.data[0] | f.data[1] << 8 | f.data[2] << 16 |
                                               static_cast<std::uint32_t>(f.data[3]) << 24);
        s.current = static_cast<std::int16_t>(f.data[4] | f.data[5] << 8);
        s.error_code = static_cast<std::uint16_t>(f.data[6] | f.data[7] << 8);
      }
    }
    m_.rpdo1(kNode, controlword, target);
    m_.run(1);
    for (const auto& f : m_.take(0x080U + kNode)) {
      s.emcy = true;
      s.emcy_bytes = bytes(f);
    }
    return s;
  }
  /// Shutdown, switch on, enable by RPDO (the mode set by SDO first).
  void enable(std::int8_t mode) {
    m_.write_ok(kNode, 0x6060, 0, static_cast<std::uint8_t>(mode), 1);
    for (const std::uint16_t cw : {0x06, 0x07, 0x0F, 0x0F, 0x0F}) cycle(cw, 0);
    ASSERT_EQ(drive_->snapshot().drive, DriveState::kOperationEnabled);
  }
};

TEST_F(Motion, CspFollowsAStepWithinTheVelocityAndAccelerationLimits) {
  m_.write_ok(kNode, 0x6065, 0, 0xFFFFFFFF, 4);  // no following error check for a step
  enable(8);
  std::vector<Sample> samples;
  for (int k = 0; k < 1500; ++k) samples.push_back(cycle(0x0F, 10000));
  double max_dp = 0, max_dv = 0, max_v = 0;
  std::int32_t max_position = 0;
  for (std::size_t k = 1; k < samples.size(); ++k) {
    max_dp = std::max<double>(max_dp, std::abs(samples[k].position - samples[k - 1].position));
    max_dv = std::max<double>(max_dv, std::abs(samples[k].velocity - samples[k - 1].velocity));
    max_v = std::max<double>(max_v, std::abs(samples[k].velocity));
    max_position = std::max(max_position, samples[k].position);
  }
  EXPECT_LE(max_dp, kMaxVelocity * 1e-3 + 1.0);
  EXPECT_LE(max_dv, kMaxAcceleration * 1e-3 + 1.0);
  EXPECT_GE(max_v, 0.99 * kMaxVelocity);  // the limit was reached, so it was tested
  EXPECT_LE(max_position, 10002);         // no overshoot
  EXPECT_NEAR(samples.back().position, 10000, 1);
  EXPECT_EQ(samples.back().statusword, 0x1637);  // target reached, following
  // It takes at least the time of the limits' trapezoid: 0.1 s up, 0.4 s at speed, 0.1 s down.
  std::size_t arrived = 0;
  while (arrived < samples.size() && std::abs(samples[arrived].position - 10000) > 10) ++arrived;
  EXPECT_GE(arrived, 585U);  // the last 10 counts take 10 ms
  EXPECT_LE(arrived, 700U);
}

TEST_F(Motion, CspTracksASmoothTrajectoryWithTheLag) {
  enable(8);
  double worst = 0;
  for (int k = 0; k < 2000; ++k) {
    const auto target = static_cast<std::int32_t>(std::lround(2000.0 * std::sin(2.0 * M_PI * k * 1e-3)));
    const Sample s = cycle(0x0F, target);
    if (k > 300)
      worst = std::max<double>(worst, std::abs(s.position - 2000.0 * std::sin(2.0 * M_PI * (k - 2) * 1e-3)));
    EXPECT_EQ(s.statusword & 0x2000, 0) << k;  // never outside the following error window
  }
  // After the start-up transient: ~12600 counts/s times the 5 ms lag.
  EXPECT_LT(worst, 120.0);
  EXPECT_GT(worst, 20.0);
}

TEST_F(Motion, ProfilePositionMovesATrapezoid) {
  m_.write_ok(kNode, 0x6081, 0, 5000, 4);
  m_.write_ok(kNode, 0x6083, 0, 50000, 4);
  enable(1);
  cycle(0x1F, 2000);  // new set-point: acts at the next SYNC
  Sample s = cycle(0x1F, 2000);
  s = cycle(0x0F, 2000);
  EXPECT_EQ(s.statusword & 0x1000, 0x1000);  // set-point acknowledged
  EXPECT_EQ(s.statusword & 0x0400, 0);       // moving: target not reached
  s = cycle(0x0F, 2000);
  s = cycle(0x0F, 2000);
  EXPECT_EQ(s.statusword & 0x1000, 0);  // bit 4 low: acknowledge cleared
  double max_dp = 0;
  std::int32_t last = s.position;
  int reached_at = -1;
  for (int k = 0; k < 800; ++k) {
    s = cycle(0x0F, 2000);
    max_dp = std::max<double>(max_dp, std::abs(s.position - last));
    last = s.position;
    if (reached_at < 0 && (s.statusword & 0x0400) != 0) reached_at = k;
  }
  EXPECT_LE(max_dp, 5.0 + 1.0);  // the profile velocity
  EXPECT_GE(max_dp, 4.0);
  // 2000 counts at 5000 counts/s with 50000 counts/s²: 0.5 s, then the lag settles.
  EXPECT_GE(reached_at, 480);
  EXPECT_LE(reached_at, 540);
  EXPECT_NEAR(s.position, 2000, 1);
  EXPECT_EQ(s.statusword, 0x0637);
}

TEST_F(Motion, ProfilePositionBuffersASetPointUnlessToldToChangeAtOnce) {
  m_.write_ok(kNode, 0x6081, 0, 5000, 4);
  m_.write_ok(kNode, 0x6083, 0, 50000, 4);
  enable(1);
  // The slowest speed seen while passing near `via`.
  const auto slowest_near = [&](const std::vector<Sample>& samples, std::int32_t via) {
    double slowest = 1e9;
    for (const auto& s : samples) {
      if (std::abs(s.position - via) <= 50) slowest = std::min<double>(slowest, std::abs(s.velocity));
    }
    return slowest;
  };
  std::vector<Sample> samples;
  cycle(0x1F, 1000);
  for (int k = 0; k < 100; ++k) samples.push_back(cycle(0x0F, 1000));
  // Bit 5 low while moving: the second set-point waits for the first target.
  cycle(0x1F, 3000);
  cycle(0x0F, 3000);
  Sample s = cycle(0x0F, 3000);
  EXPECT_EQ(s.statusword & 0x1000, 0x1000);  // the buffer is full: bit 12 stays up with bit 4 low
  for (int k = 0; k < 1000; ++k) samples.push_back(s = cycle(0x0F, 3000));
  EXPECT_LT(slowest_near(samples, 1000), 500.0);  // it stopped at 1000 first
  EXPECT_NEAR(s.position, 3000, 1);
  EXPECT_EQ(s.statusword & 0x1000, 0);
  // Bit 5 high: the new set-point replaces the running one.
  samples.clear();
  cycle(0x1F, 4000);
  for (int k = 0; k < 100; ++k) samples.push_back(cycle(0x0F, 4000));
  cycle(0x3F, 6000);
  for (int k = 0; k < 1000; ++k) samples.push_back(s = cycle(0x2F, 6000));
  EXPECT_GT(slowest_near(samples, 4000), 4000.0);  // through 4000 at speed
  EXPECT_NEAR(s.position, 6000, 1);
}

TEST_F(Motion, HaltStopsAProfileMoveAndReleasingItResumes) {
  m_.write_ok(kNode, 0x6081, 0, 5000, 4);
  m_.write_ok(kNode, 0x6083, 0, 50000, 4);
  enable(1);
  cycle(0x1F, 3000);
  Sample s;
  for (int k = 0; k < 200; ++k) s = cycle(0x0F, 3000);
  ASSERT_GT(s.velocity, 4900);
  for (int k = 0; k < 200; ++k) s = cycle(0x010F, 3000);  // halt: 0.1 s to rest at 50000 counts/s²
  EXPECT_EQ(s.velocity, 0);
  EXPECT_LT(s.position, 2000);
  EXPECT_EQ(s.statusword & 0x0400, 0x0400);  // halted at rest shows target reached
  for (int k = 0; k < 1000; ++k) s = cycle(0x0F, 3000);
  EXPECT_NEAR(s.position, 3000, 1);
}

TEST_F(Motion, QuickStopDeceleratesWithItsDeceleration) {
  m_.write_ok(kNode, 0x6085, 0, 100000, 4);
  enable(8);
  std::int32_t target = 0;
  Sample s;
  for (int k = 0; k < 300; ++k) s = cycle(0x0F, target += 10);
  ASSERT_NEAR(s.velocity, 10000, 50);
  std::vector<Sample> samples;
  for (int k = 0; k < 200; ++k) samples.push_back(cycle(0x0B, target));  // quick stop (bit 2 low)
  std::size_t stopped = 0;
  while (stopped < samples.size() && samples[stopped].velocity != 0) ++stopped;
  double max_dv = 0;
  for (std::size_t k = 3; k < stopped; ++k) {
    max_dv = std::max<double>(max_dv, std::abs(samples[k].velocity - samples[k - 1].velocity));
    EXPECT_EQ(samples[k].statusword & 0x6F, 0x07) << k;  // quick stop active while braking
  }
  EXPECT_LE(max_dv, 100.0 + 1.0);
  EXPECT_GE(max_dv, 95.0);
  // 10000 counts/s at 100000 counts/s²: 100 ms (+ the RPDO's SYNC of delay).
  EXPECT_GE(stopped, 99U);
  EXPECT_LE(stopped, 104U);
  EXPECT_EQ(samples.back().statusword, 0x0250);  // option 2: switch on disabled at rest
}

TEST_F(Motion, FollowingErrorFaultsWithEmcy8611AndResets) {
  m_.write_ok(kNode, 0x6065, 0, 100, 4);
  m_.write_ok(kNode, 0x6066, 0, 20, 2);
  enable(8);
  int emcy_at = -1;
  bool flagged = false;
  Sample s;
  for (int k = 0; k < 100 && emcy_at < 0; ++k) {
    s = cycle(0x0F, 5000);
    flagged = flagged || (s.statusword & 0x2000) != 0;
    if (s.emcy) {
      emcy_at = k;
      EXPECT_EQ(s.emcy_bytes, (Bytes{0x11, 0x86, 0x21, 0, 0, 0, 0, 0}));
    }
  }
  EXPECT_TRUE(flagged);  // statusword bit 13 before the time-out
  EXPECT_GE(emcy_at, 20);
  EXPECT_LE(emcy_at, 23);
  s = cycle(0x0F, 5000);
  EXPECT_EQ(s.statusword, 0x021F);  // fault reaction: braking on the quick stop ramp
  for (int k = 0; k < 120; ++k) s = cycle(0x0F, 5000);
  EXPECT_EQ(s.statusword, 0x0218);
  EXPECT_EQ(s.error_code, 0x8611);
  EXPECT_EQ(m_.read_value(kNode, 0x603F, 0), 0x8611U);
  EXPECT_EQ(m_.read_value(kNode, 0x1001, 0), 0x21U);
  const std::int32_t frozen = drive_->snapshot().position;
  m_.run(50);
  EXPECT_EQ(drive_->snapshot().position, frozen);  // a faulted drive holds no torque: no motion
  cycle(0x80, frozen);
  s = cycle(0x00, frozen);
  EXPECT_TRUE(s.emcy);
  EXPECT_EQ(s.emcy_bytes, (Bytes{0, 0, 0, 0, 0, 0, 0, 0}));
  s = cycle(0x00, frozen);
  EXPECT_EQ(s.statusword, 0x0250);
  EXPECT_EQ(m_.read_value(kNode, 0x603F, 0), 0U);
}

}  // namespace
}  // namespace softgrasp::canopen_sim
