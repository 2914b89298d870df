#include "softgrasp/ipc/payloads.hpp"

#include <gtest/gtest.h>

#include <set>
#include <type_traits>

#include "softgrasp/ipc/payload_traits.hpp"

namespace softgrasp::ipc {
namespace {

template <class T>
void expect_payload_rules() {
  static_assert(std::is_trivially_copyable_v<T>);
  static_assert(std::is_standard_layout_v<T>);
  static_assert(alignof(T) <= 8);
  static_assert(sizeof(T) % 8 == 0, "no tail padding: the layout is explicit");
  const ExpectedLayout l = PayloadTraits<T>::layout(ChannelKind::kLatestValue);
  EXPECT_EQ(l.type_id, T::kTypeId);
  EXPECT_EQ(l.layout_version, T::kLayoutVersion);
  EXPECT_EQ(l.payload_size, sizeof(T));
  EXPECT_FALSE(T::kDefaultChannel.empty());
}

TEST(Payloads, AllFollowTheRules) {
  expect_payload_rules<KeyPointObservation>();
  expect_payload_rules<PointCloud>();
  expect_payload_rules<ArmState>();
  expect_payload_rules<GripperCommand>();
}

TEST(Payloads, TypeIdsAreDistinct) {
  const std::set<std::uint32_t> ids{KeyPointObservation::kTypeId, PointCloud::kTypeId, ArmState::kTypeId,
                                    GripperCommand::kTypeId};
  EXPECT_EQ(ids.size(), 4u);
}

TEST(Payloads, SizesAreWhatTheContractSays) {
  EXPECT_EQ(sizeof(KeyPointObservation), 4120u);  // read every tick
  EXPECT_EQ(sizeof(PointCloud), 196632u);         // ~192 KiB: read only when frame_id changes
  EXPECT_EQ(sizeof(ArmState), 88u);
  EXPECT_EQ(sizeof(GripperCommand), 80u);
}

TEST(Payloads, DefaultsAreSafe) {
  const ArmState a{};
  EXPECT_EQ(a.driver_state, DriverState::kInitialising);
  EXPECT_EQ(a.gripper_orientation.w, 1.0);  // identity, a valid unit quaternion
  const GripperCommand c{};
  EXPECT_EQ(c.mode, CommandMode::kHold);  // a zeroed command never moves the arm
  EXPECT_EQ(c.gripper, GripperAction::kKeep);
  EXPECT_EQ(static_cast<int>(CommandMode::kHold), 0);
}

}  // namespace
}  // namespace softgrasp::ipc
