#pragma once
// The master's side of one CiA 402 drive: from the statusword it reads each
// cycle and what the driver wants (enable, disable, quick stop, fault
// reset), the controlword to send, the target position to send (cyclic
// synchronous position), and events.
//
// Paths (CiA 402 §6.1.1, figure 12; transition numbers in brackets):
//  - kEnable: Switch on disabled --shutdown 0x06 [2]--> Ready to switch on
//    --switch on 0x07 [3]--> Switched on --enable operation 0x0F [4]-->
//    Operation enabled. From Quick stop active: disable voltage 0x00 [12],
//    then the path. Not ready to switch on: 0x00 while the drive's own
//    initialisation ends [1].
//  - A fault, the drive's (it enters Fault reaction active / Fault) or the
//    master's (transition timeout), sets the request to kDisable: only
//    kFaultReset brings kEnable back.
//  - kDisable: disable voltage 0x00 from any state [7, 9, 10, 12]: torque off.
//  - kQuickStop: quick stop 0x02 [11 from Operation enabled, 7/10 elsewhere];
//    the drive decelerates by its quick stop option code (0x605A).
//  - kFaultReset: in Fault, one cycle of 0x00 then 0x80 (bit 7's rising edge
//    acts [15]) held until the drive leaves Fault; if it has not within the
//    transition timeout, bit 7 drops for a cycle and the edge is tried again,
//    at most max_fault_reset_attempts times (then kFaultResetFailed, and the
//    request falls back to kDisable). Once out of Fault the request becomes
//    kEnable. kFaultReset also clears a fault the master latched itself.
// Transition timeout: while kEnable, kDisable or kQuickStop is requested and
// the drive sits in a state that is neither the goal nor a fault for longer
// than transition_timeout_ns, the master latches a fault of its own
// (kTransitionTimeout; fault_reason() names the state it stuck in) and the
// request falls back to kDisable. Quick stop active is a goal of kQuickStop
// (its deceleration takes what it takes); Not ready to switch on is a goal
// of kDisable and kQuickStop (no torque either way).
//
// The CSP rule (no jump on enable): the target position sent is the actual
// position in every cycle the drive is not yet following, that is, until it
// has reported Operation enabled in one cycle before. From the next cycle on
// (following() is true, the kEnabled event was raised one cycle earlier)
// the commanded target is sent; the caller must start its trajectory at the
// actual position it read when kEnabled was raised. A commanded step larger
// than max_target_step (per cycle) is not sent: the previous target is kept
// and kTargetStepLimited is raised (a guard, not a trajectory generator).
//
// Following error: statusword bit 13 (the drive's own window, 0x6065/0x6066),
// or |last target sent − actual| above following_error_window for longer
// than following_error_time_ns → kFollowingError once per episode; the
// episode ends when both are clear again.
//
// Only the state-machine bits (0-3, 7) are produced; mode-specific bits
// (4-6, 8: profile position's new set-point, halt) are the caller's to OR in.
//
// Real-time contract: step() and request() never allocate, never throw.

#include <cstdint>
#include <string_view>

#include "softgrasp/canopen/protocol.hpp"

namespace softgrasp::canopen {

enum class DriveRequest : std::uint8_t {
  kDisable = 0,
  kEnable,
  kQuickStop,
  kFaultReset,
};

[[nodiscard]] std::string_view to_string(DriveRequest request) noexcept;

/// Events of one step, as a bit set.
namespace drive_event {
inline constexpr std::uint16_t kFaultEntered = 1U << 0;  ///< the drive entered Fault reaction active / Fault
inline constexpr std::uint16_t kEnabled = 1U << 1;       ///< the drive entered Operation enabled
inline constexpr std::uint16_t kDisabled = 1U << 2;      ///< the drive left Operation enabled
inline constexpr std::uint16_t kQuickStopEntered = 1U << 3;   ///< the drive entered Quick stop active
inline constexpr std::uint16_t kTransitionTimeout = 1U << 4;  ///< a state not reached in time: master fault
inline constexpr std::uint16_t kFaultCleared = 1U << 5;       ///< a fault reset took the drive out of Fault
inline constexpr std::uint16_t kFaultResetFailed = 1U << 6;   ///< every fault reset attempt failed
inline constexpr std::uint16_t kFollowingError = 1U << 7;     ///< a following error episode began
inline constexpr std::uint16_t kTargetStepLimited = 1U << 8;  ///< a commanded step over max_target_step held
}  // namespace drive_event

struct DriveSettings {
  /// Longest a state on the way to the requested one may last. [ns]
  std::int64_t transition_timeout_ns = 500'000'000;
  /// Rising edges of controlword bit 7 tried before giving up.
  int max_fault_reset_attempts = 3;
  /// |target − actual| beyond this is a following error (0: only bit 13). [position units]
  std::int64_t following_error_window = 0;
  /// How long the window may be exceeded before the event. [ns]
  std::int64_t following_error_time_ns = 10'000'000;
  /// Largest change of the target position between two cycles (0: no limit). [position units]
  std::int64_t max_target_step = 0;
};

/// What to send this cycle.
struct DriveCommand {
  std::uint16_t controlword = cw::kDisableVoltage;
  /// Target position for the RPDO. [position units]
  std::int32_t target_position = 0;
  /// drive_event bits raised by this step.
  std::uint16_t events = 0;
};

class Cia402Drive {
 public:
  explicit Cia402Drive(DriveSettings settings = {}) noexcept;

  /// What the driver wants; takes effect at the next step. A new kFaultReset
  /// restarts the attempt count.
  void request(DriveRequest request) noexcept;

  /// One cycle: the statusword and actual position just received, the
  /// target the caller wants, the cycle's time. [position units], [ns]
  DriveCommand step(std::uint16_t statusword, std::int32_t position_actual, std::int32_t commanded_target,
                    std::int64_t now_ns) noexcept;

  [[nodiscard]] DriveState state() const noexcept { return state_; }
  [[nodiscard]] DriveRequest requested() const noexcept { return request_; }
  /// Operation enabled for at least one cycle before this one: commanded targets are sent.
  [[nodiscard]] bool following() const noexcept { return following_; }
  /// A fault (the drive's, or the master's transition timeout) not yet reset.
  [[nodiscard]] bool faulted() const noexcept { return fault_reason_ != nullptr; }
  /// Why faulted() (static text); empty when not faulted.
  [[nodiscard]] std::string_view fault_reason() const noexcept;
  [[nodiscard]] bool following_error() const noexcept { return following_error_active_; }
  [[nodiscard]] int fault_reset_attempts() const noexcept { return reset_attempts_; }
  [[nodiscard]] std::uint16_t last_statusword() const noexcept { return statusword_; }
  [[nodiscard]] const DriveSettings& settings() const noexcept { return settings_; }

 private:
  enum class ResetPhase : std::uint8_t { kLow, kHigh };

  [[nodiscard]] std::uint16_t controlword_for(DriveState state) const noexcept;
  [[nodiscard]] bool at_goal(DriveState state) const noexcept;
  std::uint16_t fault_reset_step(std::int64_t now_ns, std::uint16_t& events) noexcept;
  void check_following_error(std::uint16_t statusword, std::int32_t actual, std::int64_t now_ns,
                             std::uint16_t& events) noexcept;

  DriveSettings settings_;
  DriveRequest request_ = DriveRequest::kDisable;
  DriveState state_ = DriveState::kNotReadyToSwitchOn;
  bool first_step_ = true;
  bool restart_timer_ = false;
  std::uint16_t statusword_ = 0;
  std::int64_t state_since_ns_ = 0;
  bool following_ = false;
  std::int32_t last_target_ = 0;
  const char* fault_reason_ = nullptr;
  // Fault reset.
  ResetPhase reset_phase_ = ResetPhase::kLow;
  int reset_attempts_ = 0;
  std::int64_t reset_high_since_ns_ = 0;
  // Following error.
  bool window_exceeded_ = false;
  std::int64_t window_exceeded_since_ns_ = 0;
  bool following_error_active_ = false;
};

/// Profile position's set-point handshake (CiA 402 §12, the gripper's
/// mode): a new target is handed over with controlword bit 4 (new
/// set-point) and bit 5 (change set immediately); bit 4 stays high until the
/// drive acknowledges with statusword bit 12, then drops, and the next
/// different target is handed over once the acknowledge has cleared. The
/// target in the RPDO is the one being handed over (or the last accepted).
/// Never allocates, never throws.
class ProfilePositionSetpoint {
 public:
  struct Output {
    std::uint16_t controlword_bits = 0;  ///< bits 4 and 5 to OR into the controlword
    std::int32_t target_position = 0;    ///< [position units]
  };
  /// `following`: the drive is enabled (Cia402Drive::following()); while it
  /// is not, nothing is handed over and `target` is only remembered as the
  /// starting point (the actual position the drive holds).
  Output step(bool following, std::int32_t target, std::uint16_t statusword) noexcept;
  [[nodiscard]] bool pending() const noexcept { return pending_; }

 private:
  bool pending_ = false;
  std::int32_t accepted_ = 0;
  std::int32_t handing_ = 0;
};

}  // namespace softgrasp::canopen
