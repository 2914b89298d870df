#pragma once
// The configuration of one softgrasp-arm process (`softgrasp-arm --config
// arm.yaml`): one arm of six CiA 402 joint drives and a gripper drive on
// one CAN bus, as plain aggregates. arm_config_loader.hpp fills and
// validates them (docs/arm.md lists every key); defaults are the values the
// shipped virtual arm runs with. SI units throughout; CAN timings in
// seconds here, converted to the protocol's units (ms, µs) by the master.

#include <array>
#include <cstdint>
#include <string>

#include "softgrasp/kinematics/arm_model.hpp"
#include "softgrasp/rt/realtime_settings.hpp"

namespace softgrasp::arm {

inline constexpr std::size_t kJointCount = kinematics::kNumJoints;

enum class CanBackend : std::uint8_t {
  kSocketCan,  ///< a Linux CAN interface (can0, vcan0)
  kMock,       ///< the in-process virtual CAN bus with simulated CiA 402 drives (docs/arm.md, "The mock arm")
};

struct CanSettings {
  CanBackend backend = CanBackend::kMock;
  /// SocketCAN interface name (backend socketcan).
  std::string interface = "can0";
  /// SYNC period: the driver's cycle. [s]
  double sync_period_s = 0.001;
  /// Heartbeat producer time written to every drive (0x1017). [s]
  double heartbeat_period_s = 0.05;
  /// A drive whose heartbeat is older than this is lost (a fault). [s]
  double heartbeat_timeout_s = 0.15;
  /// One SDO transfer at boot. [s]
  double sdo_timeout_s = 0.1;
  /// From NMT reset to every drive in Operation enabled. [s]
  double boot_timeout_s = 5.0;
};

/// One joint's drive (its link and limits are in ArmConfig::kinematics).
struct JointDrive {
  std::uint8_t node_id = 0;  ///< CANopen node id, 1..127
  /// Drive position units per radian at the joint (encoder counts × gear ratio / 2π).
  double counts_per_rad = 166886.0;
  /// |target − actual| beyond this is a following error (0x6065, and the driver's own check). [rad]
  double following_error_window_rad = 0.05;
};

/// The gripper: one drive whose position is the jaw opening.
struct GripperSettings {
  std::uint8_t node_id = 7;
  double counts_per_m = 1.0e6;     ///< drive units per metre of jaw opening
  double open_m = 0.03;            ///< opening commanded by GripperAction::kOpen [m]
  double closed_m = 0.0;           ///< the mechanical closed end [m]
  double speed_m_s = 0.05;         ///< jaw speed [m/s]
  double acceleration_m_s2 = 0.5;  ///< [m/s^2]
  /// Stopped this far short of closed_m with the drive still pushing: grasped. [m]
  double grasp_detection_m = 0.001;
  /// Following error that says the jaws are blocked (on tissue, or jammed). [m]
  double blocked_following_error_m = 0.002;
  /// Blocked before reaching the tissue-holding range for this long: jam. [s]
  double jam_timeout_s = 0.5;
};

struct ChannelSettings {
  std::string cell;                                 ///< the cell name of the segments (softgraspd's `name`)
  std::string arm_state = "arm_state";              ///< ArmState latest value, written here
  std::string gripper_command = "gripper_command";  ///< GripperCommand ring, read here
};

/// The simulated drives behind the mock backend (the virtual CAN bus).
struct MockArmSettings {
  double lag_s = 0.002;  ///< first-order lag of each drive's position loop [s]
  /// Initial joint positions [rad] (a pose inside the workspace).
  std::array<double, kJointCount> initial_joints_rad{0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0};
  /// Width of tissue between the jaws when the gripper closes (0: nothing). [m]
  double object_width_m = 0.004;
};

struct ArmConfig {
  std::string source_file;  ///< the YAML this came from (for messages)
  std::string name;         ///< `name`, or the file's stem (logs, STATUS=)
  CanSettings can;
  std::array<JointDrive, kJointCount> drives{};
  /// The links (standard DH), joint limits, tool (flange <- jaws) and base (cell <- arm base).
  kinematics::ArmParameters kinematics;
  GripperSettings gripper;
  /// Workspace box of the tool centre point, cell frame [m]: a target outside is refused.
  std::array<double, 3> workspace_min_m{-1.0, -1.0, -1.0};
  std::array<double, 3> workspace_max_m{1.0, 1.0, 1.0};
  /// No fresh command for this long: quick stop (ArmFault::kCommandTimeout). [s]
  double command_timeout_s = 0.2;
  ChannelSettings channels;
  /// Below softgraspd's loop (80 by default): the arm follows the daemon's commands.
  rt::RealtimeSettings realtime{.policy = rt::RealtimePolicy::kBestEffort,
                                .priority = 70,
                                .cpu = -1,
                                .mlockall = true,
                                .factorization_priority = 0,
                                .spin_before_release_us = 0};
  MockArmSettings mock;
};

}  // namespace softgrasp::arm
