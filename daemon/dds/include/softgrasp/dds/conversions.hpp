#pragma once
// messages:: samples <-> the idlc-generated C types (idl/softgrasp.idl).
//
// Outbound: a *Wire object owns one C sample plus fixed arrays its bounded
// sequences point into (_release = false), allocated once when the object
// is made; to_wire() only copies, so the publisher path allocates nothing
// beyond what Cyclone does inside dds_write. Counts above the bounds are
// clamped (to_wire returns false then).
// Inbound: from_wire() copies a (loaned) C sample into a messages:: sample;
// sequences longer than the bound (a foreign writer with other bounds) and
// enum values out of range are cut/mapped and reported by returning false.

#include <array>
#include <string>

#include "softgrasp.h"
#include "softgrasp/messages/samples.hpp"

namespace softgrasp::dds {

static_assert(softgrasp_msg_MAX_FEATURES == messages::kMaxFeatures);
static_assert(softgrasp_msg_MAX_ARMS == messages::kMaxArms);
static_assert(softgrasp_msg_MAX_RANKING == messages::kMaxRanking);
static_assert(softgrasp_msg_MAX_GOAL_POINTS == messages::kMaxGoalPoints);
static_assert(sizeof(softgrasp_msg_Text) == messages::kMaxTextLength);

/// Owns a C sample whose sequences point into this object: not copyable,
/// not movable (the pointers would dangle); make it once, reuse it.
class WireBase {
 public:
  WireBase() = default;
  WireBase(const WireBase&) = delete;
  WireBase& operator=(const WireBase&) = delete;
  WireBase(WireBase&&) = delete;
  WireBase& operator=(WireBase&&) = delete;
  ~WireBase() = default;
};

struct TissueStateWire : WireBase {
  TissueStateWire();
  softgrasp_msg_TissueState sample{};
  std::array<softgrasp_msg_Vec3, messages::kMaxFeatures> positions{};
  std::array<softgrasp_msg_Vec3, messages::kMaxFeatures> targets{};
  std::array<std::uint32_t, messages::kMaxArms> grasp_nodes{};
  std::array<softgrasp_msg_Vec3, messages::kMaxArms> last_command{};
};

struct GraspPlanWire : WireBase {
  GraspPlanWire();
  softgrasp_msg_GraspPlan sample{};
  std::array<std::uint32_t, messages::kMaxArms> chosen_nodes{};
  std::array<softgrasp_msg_GraspPlanEntry, messages::kMaxRanking> ranking{};
  std::array<std::array<std::uint32_t, messages::kMaxArms>, messages::kMaxRanking> ranking_nodes{};
};

struct GoalWire : WireBase {
  GoalWire();
  softgrasp_msg_Goal sample{};
  std::array<softgrasp_msg_Vec3, messages::kMaxFeatures> current{};
  std::array<softgrasp_msg_Vec3, messages::kMaxFeatures> target{};
  std::array<softgrasp_msg_CloudPoint, messages::kMaxGoalPoints> cloud{};
};

// Sequence-free types: the C struct itself is the wire object.
struct ModeTransitionWire : WireBase {
  softgrasp_msg_ModeTransition sample{};
};
struct LoopStatisticsWire : WireBase {
  softgrasp_msg_LoopStatistics sample{};
};
struct HealthWire : WireBase {
  softgrasp_msg_Health sample{};
};
struct CommandWire : WireBase {
  softgrasp_msg_Command sample{};
};
struct CommandReplyWire : WireBase {
  softgrasp_msg_CommandReply sample{};
};

// to_wire: true if everything fit (else counts were clamped to the bounds).
bool to_wire(const messages::TissueState& in, TissueStateWire& out) noexcept;
bool to_wire(const messages::GraspPlan& in, GraspPlanWire& out) noexcept;
bool to_wire(const messages::Goal& in, GoalWire& out) noexcept;
bool to_wire(const messages::ModeTransition& in, ModeTransitionWire& out) noexcept;
bool to_wire(const messages::LoopStatistics& in, LoopStatisticsWire& out) noexcept;
bool to_wire(const messages::Health& in, HealthWire& out) noexcept;
bool to_wire(const messages::Command& in, CommandWire& out) noexcept;
bool to_wire(const messages::CommandReply& in, CommandReplyWire& out) noexcept;

// from_wire: true if everything fit and every enum was in range.
bool from_wire(const softgrasp_msg_TissueState& in, messages::TissueState& out) noexcept;
bool from_wire(const softgrasp_msg_GraspPlan& in, messages::GraspPlan& out) noexcept;
bool from_wire(const softgrasp_msg_Goal& in, messages::Goal& out) noexcept;
bool from_wire(const softgrasp_msg_ModeTransition& in, messages::ModeTransition& out) noexcept;
bool from_wire(const softgrasp_msg_LoopStatistics& in, messages::LoopStatistics& out) noexcept;
bool from_wire(const softgrasp_msg_Health& in, messages::Health& out) noexcept;
bool from_wire(const softgrasp_msg_Command& in, messages::Command& out) noexcept;
bool from_wire(const softgrasp_msg_CommandReply& in, messages::CommandReply& out) noexcept;

/// What makes a received goal unusable, naming its field and index as the
/// IDL does ("key_point_target_m[3].y is NaN", "cloud[17].z is inf", "129 key
/// points, more than the 128 a goal carries"); "" if nothing does. Only the
/// first `key_point_count` / `cloud_count` entries are looked at. The
/// planning thread rejects such a goal with "goal <id>: <this>".
[[nodiscard]] std::string goal_problem(const messages::Goal& goal);

}  // namespace softgrasp::dds
