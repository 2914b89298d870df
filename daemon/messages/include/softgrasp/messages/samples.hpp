#pragma once
// Daemon-side samples of the DDS topics (idl/ holds the wire types; the DDS
// bridge converts). These are what crosses threads inside softgraspd: the
// loop thread fills them without allocating and pushes them into a
// lock-free queue; the non-RT publisher thread converts and writes them.
// Inbound goals and commands travel the other way through a lock-free slot.
//
// Rules: trivially copyable, fixed capacity (the kMax* bounds are also the
// IDL bounds), SI units, times CLOCK_MONOTONIC [ns] unless said otherwise.

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>
#include <type_traits>

#include "softgrasp/core/enum_names.hpp"
#include "softgrasp/ipc/payloads.hpp"

namespace softgrasp::messages {

using ipc::Vec3;

inline constexpr std::uint32_t kMaxFeatures = 128;  ///< = ipc KeyPointObservation::kMaxKeyPoints
inline constexpr std::uint32_t kMaxArms = 2;
inline constexpr std::uint32_t kMaxRanking = 256;      ///< ranking entries kept in a plan (k=2 of 20: 190)
inline constexpr std::uint32_t kMaxTextLength = 160;   ///< bytes incl. the terminating NUL
inline constexpr std::uint32_t kMaxGoalPoints = 4096;  ///< goal point cloud points (bounded topic)

/// TissueState::grasp_nodes while no plan is in force.
inline constexpr std::uint32_t kNoGraspNode = 0xFFFFFFFFU;

/// A NUL-terminated bounded string (no allocation).
struct BoundedText {
  std::array<char, kMaxTextLength> chars{};
};

enum class Mode : std::uint8_t {
  kIdle = 0,          ///< no goal, or goal received but not planned
  kPlanned = 1,       ///< a plan is ready; waiting for start
  kApproaching = 2,   ///< gripper(s) moving to the grasp point(s) and closing
  kManipulating = 3,  ///< closed loop running
  kConverged = 4,     ///< feature error below tolerance; holding
  kStalled = 5,       ///< error stopped decreasing above tolerance; holding
  kPaused = 6,        ///< operator pause; holding
  kFault = 7,         ///< see the transition reason / health; holding
};

/// Published on every mode change (also carried in TissueState).
struct ModeTransition {
  std::int64_t time_ns = 0;
  Mode from = Mode::kIdle;
  Mode to = Mode::kIdle;
  BoundedText reason;  ///< e.g. "observation stale (62 ms > 50 ms)"
};

/// Per loop step (topic softgrasp/tissue_state; best effort, keep last 1).
struct TissueState {
  std::int64_t time_ns = 0;
  std::uint64_t step = 0;
  Mode mode = Mode::kIdle;
  std::uint32_t feature_count = 0;
  std::array<Vec3, kMaxFeatures> feature_positions_m{};  ///< observed [m], cell frame
  std::array<Vec3, kMaxFeatures> feature_targets_m{};    ///< goal [m], cell frame
  double feature_error_m = 0.0;                          ///< RMS feature distance (measured ones) [m]
  double shape_error_m2 = 0.0;                           ///< e_s (paper eq. 15) [m^2]
  double chamfer_m = 0.0;                                ///< Chamfer distance, 0 if no cloud [m]
  std::uint32_t arm_count = 0;
  /// Mesh node tags of the plan in force; kNoGraspNode while there is none
  /// (idle, or after stop/reset: the cycle's placeholder grasp is not shown).
  std::array<std::uint32_t, kMaxArms> grasp_nodes{};
  std::array<Vec3, kMaxArms> last_command_m{};  ///< last commanded gripper positions [m]
  double compliance_age_s = 0.0;                ///< age of the W/J in use [s]; -1: the W at rest
};

/// Result of a planning request (topic softgrasp/grasp_plan; reliable, transient local).
struct GraspPlanEntry {
  std::array<std::uint32_t, kMaxArms> nodes{};  ///< mesh node tags
  double predicted_error = 0.0;                 ///< e_f predicted (sum of squared distances) [m^2]
};
struct GraspPlan {
  std::int64_t time_ns = 0;
  std::uint64_t request_id = 0;
  BoundedText method;  ///< exact | sparse | paper | distance
  std::uint32_t arm_count = 0;
  std::array<std::uint32_t, kMaxArms> chosen_nodes{};
  std::uint32_t ranking_count = 0;
  std::array<GraspPlanEntry, kMaxRanking> ranking{};  ///< best first
  double compliance_ms = 0.0;                         ///< W for all candidates [ms]
  double selection_ms = 0.0;                          ///< selection QP(s) [ms]
  double total_ms = 0.0;
};

/// Loop timing over the last reporting window (topic softgrasp/loop_stats).
struct LoopStatistics {
  std::int64_t time_ns = 0;
  double period_s = 0.0;  ///< configured period [s]
  std::uint64_t steps = 0;
  std::uint64_t overruns = 0;                                               ///< total since start
  double exec_p50_s = 0.0, exec_p99_s = 0.0, exec_max_s = 0.0;              ///< execution time [s]
  double lateness_p50_s = 0.0, lateness_p99_s = 0.0, lateness_max_s = 0.0;  ///< wake-up lateness [s]
};

enum class HealthState : std::uint8_t { kOk = 0, kWarning = 1, kError = 2, kStale = 3 };

/// Per component (topic softgrasp/health; reliable, transient local, liveliness).
struct Health {
  std::int64_t time_ns = 0;
  BoundedText component;  ///< "softgraspd", "loop", "camera", "arm0", ...
  HealthState state = HealthState::kOk;
  std::uint32_t fault_codes = 0;  ///< component-specific bits (ipc::ArmFault for arms)
  BoundedText text;
};

/// Operator goal (topic softgrasp/goal).
struct Goal {
  std::uint64_t request_id = 0;
  std::uint32_t arm_count = 1;
  BoundedText method;  ///< "" = default (exact)
  /// Key-point goal: current and target positions [m], cell frame.
  std::uint32_t key_point_count = 0;
  std::array<Vec3, kMaxFeatures> key_point_current_m{};
  std::array<Vec3, kMaxFeatures> key_point_target_m{};
  /// Point-cloud goal (used when key_point_count == 0): target surface [m].
  std::uint32_t cloud_count = 0;
  std::array<ipc::CloudPoint, kMaxGoalPoints> cloud{};
};

enum class CommandKind : std::uint8_t { kPlan = 0, kStart, kPause, kResume, kStop, kAbort, kReset };

/// The operators' names of CommandKind (`softgrasp cmd plan`), in the enum's order.
inline constexpr std::array<std::string_view, 7> kCommandKindNames{"plan", "start", "pause", "resume",
                                                                   "stop", "abort", "reset"};
static_assert(kCommandKindNames.size() == static_cast<std::size_t>(CommandKind::kReset) + 1);

/// One of kCommandKindNames; nullopt for anything else.
[[nodiscard]] constexpr std::optional<CommandKind> parse_command_kind(std::string_view name) {
  return core::enum_from_name<CommandKind>(kCommandKindNames, name);
}

/// Operator command (topic softgrasp/command) and its reply (softgrasp/command_reply).
struct Command {
  std::uint64_t request_id = 0;
  CommandKind kind = CommandKind::kPlan;
};
struct CommandReply {
  std::uint64_t request_id = 0;
  bool accepted = false;
  BoundedText reason;  ///< why not, or what happened ("planning started")
};

static_assert(std::is_trivially_copyable_v<TissueState> && std::is_trivially_copyable_v<GraspPlan> &&
              std::is_trivially_copyable_v<LoopStatistics> && std::is_trivially_copyable_v<Health> &&
              std::is_trivially_copyable_v<Goal> && std::is_trivially_copyable_v<Command> &&
              std::is_trivially_copyable_v<CommandReply> && std::is_trivially_copyable_v<ModeTransition>);

}  // namespace softgrasp::messages
