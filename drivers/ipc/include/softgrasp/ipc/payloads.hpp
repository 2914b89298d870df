#pragma once
// The payloads of the driver <-> daemon channels.
//
// Rules (docs/ipc.md, "Versioning"):
//  - fixed size, trivially copyable, standard layout (PayloadTraits checks);
//  - SI units in every field's comment; times are CLOCK_MONOTONIC [ns] on
//    this host (producer and daemon share the clock);
//  - positions and orientations are in the cell frame (the robot base
//    frame); the camera driver applies the camera extrinsics;
//  - explicit reserved bytes instead of implicit padding, so the layout is
//    the same for every compiler and no byte is left uninitialised;
//  - kTypeId never reused; kLayoutVersion bumped on any change to a struct
//    (fields, types, order, units, enum values, capacities). The size
//    static_asserts below fail the build on an unintended change: update
//    them together with kLayoutVersion.
//
// Key points and the point cloud are separate channels: the key points
// (4 KiB) are read every tick, the cloud (192 KiB) only when its frame_id
// changes (read_if_new), so the loop does not copy 192 KiB per tick.

#include <array>
#include <cstdint>
#include <string_view>

namespace softgrasp::ipc {

/// A position or displacement. [m]
struct Vec3 {
  double x = 0.0;  ///< [m]
  double y = 0.0;  ///< [m]
  double z = 0.0;  ///< [m]
};

/// A rotation as a unit quaternion, scalar first. Dimensionless; |q| = 1.
struct Quaternion {
  double w = 1.0;
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

// ---------------------------------------------------------------------------
// Camera -> daemon
// ---------------------------------------------------------------------------

/// One tracked feature point.
struct KeyPoint {
  /// Feature id as named in the scene (the tracked feature's mesh node tag).
  std::uint32_t id = 0;
  /// 1 if detected in this frame; 0 if occluded or lost (position unspecified).
  std::uint8_t valid = 0;
  std::uint8_t reserved[3] = {};
  /// Measured position in the cell frame. [m]
  Vec3 position_m;
};
static_assert(sizeof(KeyPoint) == 32);

/// Tracked feature points of one camera frame. Channel kind: latest value.
struct KeyPointObservation {
  static constexpr std::uint32_t kTypeId = 0x53470001;
  static constexpr std::uint32_t kLayoutVersion = 1;
  static constexpr std::string_view kDefaultChannel = "keypoints";
  static constexpr std::uint32_t kMaxKeyPoints = 128;

  /// Exposure time of the frame, CLOCK_MONOTONIC. [ns]
  std::int64_t capture_time_ns = 0;
  /// Camera frame counter (+1 per frame); the PointCloud of the same frame
  /// carries the same id.
  std::uint64_t frame_id = 0;
  /// Entries of key_points in use, <= kMaxKeyPoints.
  std::uint32_t count = 0;
  std::uint32_t reserved = 0;
  std::array<KeyPoint, kMaxKeyPoints> key_points{};
};
static_assert(sizeof(KeyPointObservation) == 24 + 128 * 32, "layout changed: bump kLayoutVersion");

/// One surface point. float: at <= 2 m from the origin float spacing is
/// < 0.25 um, far below depth-camera noise, and it halves the cloud.
struct CloudPoint {
  float x_m = 0.0F;  ///< [m], cell frame
  float y_m = 0.0F;  ///< [m], cell frame
  float z_m = 0.0F;  ///< [m], cell frame
};
static_assert(sizeof(CloudPoint) == 12);

/// A bounded, already down-sampled surface point cloud of one frame.
/// 16384 x 12 B = 192 KiB. Channel kind: latest value.
struct PointCloud {
  static constexpr std::uint32_t kTypeId = 0x53470002;
  static constexpr std::uint32_t kLayoutVersion = 1;
  static constexpr std::string_view kDefaultChannel = "cloud";
  static constexpr std::uint32_t kMaxPoints = 16384;

  /// Exposure time of the frame, CLOCK_MONOTONIC. [ns]
  std::int64_t capture_time_ns = 0;
  /// Camera frame counter, as in KeyPointObservation.
  std::uint64_t frame_id = 0;
  /// Entries of points in use, <= kMaxPoints.
  std::uint32_t count = 0;
  std::uint32_t reserved = 0;
  std::array<CloudPoint, kMaxPoints> points{};
};
static_assert(sizeof(PointCloud) == 24 + 16384 * 12, "layout changed: bump kLayoutVersion");

// ---------------------------------------------------------------------------
// Arm -> daemon
// ---------------------------------------------------------------------------

enum class GraspState : std::uint8_t {
  kUnknown = 0,
  kOpen = 1,  ///< jaws open, nothing held
  kClosing = 2,
  kGrasped = 3,      ///< closed on tissue (stopped before fully closed)
  kClosedEmpty = 4,  ///< fully closed on nothing: a missed grasp
  kOpening = 5,
};

enum class DriverState : std::uint8_t {
  kInitialising = 0,  ///< not yet accepting commands
  kReady = 1,         ///< idle, accepting commands
  kMoving = 2,        ///< executing a move command
  kHolding = 3,       ///< holding position (hold command or no fresh command)
  kQuickStopped = 4,  ///< stopped by a quick-stop; needs a hold/move to resume
  kFault = 5,         ///< see fault_bits; commands refused until cleared
};

/// Bits of ArmState::fault_bits.
struct ArmFault {
  static constexpr std::uint32_t kEmergencyStop = 1u << 0;
  static constexpr std::uint32_t kBusError = 1u << 1;        ///< CAN / fieldbus error
  static constexpr std::uint32_t kCommandTimeout = 1u << 2;  ///< no fresh command within the driver's timeout
  static constexpr std::uint32_t kJointLimit = 1u << 3;
  static constexpr std::uint32_t kWorkspaceLimit = 1u << 4;  ///< target outside the driver's box
  static constexpr std::uint32_t kOverForce = 1u << 5;       ///< force/torque limit exceeded
  static constexpr std::uint32_t kGripperJam = 1u << 6;
  static constexpr std::uint32_t kCommandRejected =
      1u << 7;  ///< last command invalid (e.g. non-unit quaternion)
  static constexpr std::uint32_t kTrackingError = 1u << 8;  ///< following error too large
  static constexpr std::uint32_t kInternal = 1u << 31;
};

/// Measured state of one arm and its gripper. Channel kind: latest value.
struct ArmState {
  static constexpr std::uint32_t kTypeId = 0x53470003;
  static constexpr std::uint32_t kLayoutVersion = 1;
  static constexpr std::string_view kDefaultChannel = "arm_state";

  /// When the state was measured, CLOCK_MONOTONIC. [ns]
  std::int64_t time_ns = 0;
  /// GripperCommand::sequence of the last command the driver accepted
  /// (0: none in this daemon generation).
  std::uint64_t last_command_sequence = 0;
  /// Gripper (tool centre point) position in the cell frame. [m]
  Vec3 gripper_position_m;
  /// Gripper orientation, cell frame <- gripper frame; unit quaternion.
  Quaternion gripper_orientation;
  /// Distance between the jaws. [m]
  double gripper_opening_m = 0.0;
  /// ArmFault bits; 0 when healthy.
  std::uint32_t fault_bits = 0;
  GraspState grasp_state = GraspState::kUnknown;
  DriverState driver_state = DriverState::kInitialising;
  std::uint8_t reserved[2] = {};
};
static_assert(sizeof(ArmState) == 88, "layout changed: bump kLayoutVersion");

// ---------------------------------------------------------------------------
// Daemon -> arm
// ---------------------------------------------------------------------------

enum class CommandMode : std::uint8_t {
  kHold = 0,       ///< stay where you are (pose fields ignored)
  kMove = 1,       ///< go to / by the pose below, within the driver's limits
  kQuickStop = 2,  ///< stop now, as fast as safely possible
};

enum class PoseReference : std::uint8_t {
  kAbsolute = 0,   ///< position_m / orientation are the target pose
  kIncrement = 1,  ///< position_m / orientation are added to / composed with the current target
};

enum class GripperAction : std::uint8_t {
  kKeep = 0,  ///< leave the jaws as they are
  kOpen = 1,
  kClose = 2,  ///< close until grasped or fully closed
};

/// One command for one arm. Channel kind: SPSC ring (every command counts).
struct GripperCommand {
  static constexpr std::uint32_t kTypeId = 0x53470004;
  static constexpr std::uint32_t kLayoutVersion = 1;
  static constexpr std::string_view kDefaultChannel = "gripper_command";

  /// When the daemon issued the command, CLOCK_MONOTONIC. [ns]
  std::int64_t time_ns = 0;
  /// Strictly increasing from 1 within one daemon generation (the ring's
  /// generation). The driver echoes it in ArmState::last_command_sequence
  /// and ignores a sequence it has already applied (a restarted driver may
  /// see the last command twice).
  std::uint64_t sequence = 0;
  CommandMode mode = CommandMode::kHold;
  PoseReference reference = PoseReference::kIncrement;
  GripperAction gripper = GripperAction::kKeep;
  std::uint8_t reserved[5] = {};
  /// kAbsolute: target gripper position, cell frame [m];
  /// kIncrement: displacement to add, cell frame [m].
  Vec3 position_m;
  /// kAbsolute: target orientation (cell <- gripper); kIncrement: rotation
  /// to pre-multiply, in the cell frame. Unit quaternion.
  Quaternion orientation;
};
static_assert(sizeof(GripperCommand) == 80, "layout changed: bump kLayoutVersion");

}  // namespace softgrasp::ipc
