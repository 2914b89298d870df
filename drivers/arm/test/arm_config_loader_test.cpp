// The arm config: the shipped file loads; every mistake is an InputError
// naming the file, the key path and what was expected.

#include "softgrasp/arm/arm_config_loader.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "softgrasp/core/error.hpp"

namespace softgrasp::arm {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

const std::string kShipped = SOFTGRASP_SOURCE_DIR "/config/arms/mock_arm.yaml";

std::string shipped_text() {
  std::ifstream in(kShipped);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The error parsing `text` gives ("" if it parses).
std::string error_of(const std::string& text) {
  try {
    (void)parse_arm_config(text, "arm.yaml");
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

/// The shipped file with the first match of `pattern` replaced.
std::string edited(const std::string& pattern, const std::string& replacement) {
  const std::string text = shipped_text();
  const std::regex re(pattern);
  EXPECT_TRUE(std::regex_search(text, re)) << pattern;
  return std::regex_replace(text, re, replacement, std::regex_constants::format_first_only);
}

TEST(ArmConfig, ShippedMockArmLoads) {
  const ArmConfig c = load_arm_config(kShipped);
  EXPECT_EQ(c.name, "arm0");
  EXPECT_EQ(c.can.backend, CanBackend::kMock);
  EXPECT_DOUBLE_EQ(c.can.sync_period_s, 0.001);
  EXPECT_EQ(c.drives[0].node_id, 1);
  EXPECT_EQ(c.drives[5].node_id, 6);
  EXPECT_DOUBLE_EQ(c.kinematics.joints[1].dh.a_m, -0.425);
  EXPECT_DOUBLE_EQ(c.kinematics.joints[2].upper_rad, 3.1416);
  EXPECT_EQ(c.gripper.node_id, 7);
  EXPECT_DOUBLE_EQ(c.kinematics.tool.translation().z(), 0.15);
  EXPECT_DOUBLE_EQ(c.kinematics.base.translation().y(), -0.4);
  // Every joint's limits made a valid model.
  EXPECT_NO_THROW(kinematics::ArmModel(c.kinematics, "arm.yaml: joints"));
  EXPECT_EQ(c.channels.cell, "mock_liver");
  EXPECT_EQ(c.realtime.priority, 70);
  EXPECT_DOUBLE_EQ(c.mock.object_width_m, 0.004);
}

TEST(ArmConfig, MistakesNameTheKeyAndWhatWasExpected) {
  struct Case {
    std::string pattern, replacement, expected;
  };
  const Case cases[] = {
      {"backend: mock", "backend: mock2", "can.backend: expected socketcan or mock, got 'mock2'"},
      {"interface: can0 ", "interface: \"can 0\" ", "can.interface: expected an interface name"},
      {"interface: can0 ", "interface: averyveryverylongname ",
       "can.interface: expected an interface name of 1 to 15"},
      {"heartbeat_period_s: 0.05", "heartbeat_period_s: 0.0505",
       "can.heartbeat_period_s: expected whole milliseconds"},
      {"heartbeat_timeout_s: 0.15", "heartbeat_timeout_s: 0.06",
       "can.heartbeat_timeout_s: expected more than 1.5"},
      {"sync_period_s: 0.001", "sync_period_s: 1",
       "can.sync_period_s: expected a number in [0.0001, 0.1] s, got 1"},
      {"node: 2,", "node: 1,", "joints[1].node: expected a node id no other drive has, got 1 twice"},
      {"node: 7", "node: 3", "gripper.node: expected a node id no joint has, got 3"},
      {"node: 4,", "node: 128,", "joints[3].node: expected an integer in [1, 127], got 128"},
      {"lower_rad: -3.1416, upper_rad: 3.1416", "lower_rad: 1.0, upper_rad: 0.5",
       "joints[2].limits.upper_rad: expected more than lower_rad (1 rad), got 0.5 rad"},
      {"speed_rad_s: 3.1416", "speed_rad_s: 0",
       "joints[0].limits.speed_rad_s: expected a number in [0.001, 20] rad/s, got 0"},
      {"alpha_rad: 0.0,  ", "alpha_rad: 0.0, b_m: 1,  ", "joints[1].dh.b_m: unknown key"},
      {"open_m: 0.02 ", "open_m: 0.0 ", "gripper.open_m: expected more than gripper.closed_m (0 m), got 0 m"},
      {"command_timeout_s: 0.2", "command_timeout_s: 0.0015",
       "command_timeout_s: expected at least two SYNC periods"},
      {"cell: mock_liver", "cell: mock.liver", "channels.arm_state"},
      {"  gripper_command: gripper_command", "  gripper_command: arm_state",
       "channels.gripper_command: expected a name other than channels.arm_state"},
      {"max_m: \\[0.25, 0.25, 0.25\\]", "max_m: [0.25, -0.3, 0.25]",
       "workspace.max_m[1]: expected more than workspace.min_m[1]"},
      {"priority: 70", "priority: 99", "realtime.priority: expected an integer in [1, 98], got 99"},
      {"initial_joints_rad: \\[[^\\]]*\\]", "initial_joints_rad: [0, 0, 4, 0, 0, 0]",
       "mock.initial_joints_rad[2]: expected a number in [-3.1416, 3.1416] rad (joints[2].limits), got 4"},
      {"command_timeout_s: 0.2", "comand_timeout_s: 0.2", "did you mean 'command_timeout_s'"},
  };
  for (const Case& c : cases) {
    const std::string error = error_of(edited(c.pattern, c.replacement));
    EXPECT_THAT(error, AllOf(HasSubstr("arm.yaml: "), HasSubstr(c.expected)))
        << c.pattern << " -> " << c.replacement;
  }
}

TEST(ArmConfig, AJointCountOtherThanSixIsRefused) {
  std::string text = shipped_text();
  const auto at = text.find("  - {node: 6,");
  ASSERT_NE(at, std::string::npos);
  text.erase(at, text.find("\n", text.find("limits:", at)) + 1 - at);
  EXPECT_THAT(
      error_of(text),
      HasSubstr("joints: expected a list of 6 joints (the driver drives a 6-axis arm), got a list of 5"));
}

TEST(ArmConfig, SocketCanNeedsItsInterface) {
  EXPECT_THAT(
      error_of(edited("backend: mock +# mock \\| socketcan\n  interface: can0 ", "backend: socketcan\n ")),
      HasSubstr("can.interface: expected the SocketCAN interface (can0) for backend socketcan"));
  EXPECT_EQ(error_of(edited("backend: mock", "backend: socketcan")), "");
}

TEST(ArmConfig, NotAFileIsNamedAsSuch) {
  try {
    (void)load_arm_config(SOFTGRASP_SOURCE_DIR "/config/arms");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot read arm config: it is a directory"));
  }
}

}  // namespace
}  // namespace softgrasp::arm
