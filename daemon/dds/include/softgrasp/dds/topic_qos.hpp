#pragma once
// The QoS of every softgrasp topic, as one table. docs/topics.md is the
// prose version of this table; change both together.
//
// Why these choices:
//  - plan, health, replies, transitions: reliable + transient-local, so a
//    monitor or operator joining late sees the latest plan, each component's
//    latest health, the last replies and the current mode;
//  - tissue state, loop statistics: periodic, only the newest matters:
//    best effort, keep-last-1, and a deadline so a reader notices a silent
//    publisher (requested-deadline-missed);
//  - health: liveliness automatic with a lease, so a crashed component's
//    health instance goes not-alive without anyone publishing "dead";
//  - goal, command: reliable, volatile (a late joiner must not act on an old
//    command).

#include <dds/dds.h>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

namespace softgrasp::dds {

enum class TopicId : std::uint8_t {
  kTissueState,
  kModeTransition,
  kGraspPlan,
  kLoopStatistics,
  kHealth,
  kGoal,
  kCommand,
  kCommandReply,
};

enum class Reliability : std::uint8_t { kBestEffort, kReliable };
enum class Durability : std::uint8_t { kVolatile, kTransientLocal };

struct TopicQos {
  TopicId id;
  std::string_view suffix;  ///< topic name = prefix + "/" + suffix
  Reliability reliability;
  Durability durability;
  std::int32_t history_depth;  ///< keep-last N
  double deadline_s;           ///< 0: none [s]
  double liveliness_lease_s;   ///< automatic liveliness lease; 0: infinite [s]
};

inline constexpr std::array<TopicQos, 8> kTopicTable = {{
    {TopicId::kTissueState, "tissue_state", Reliability::kBestEffort, Durability::kVolatile, 1, 0.1, 0.0},
    {TopicId::kModeTransition, "mode_transition", Reliability::kReliable, Durability::kTransientLocal, 16,
     0.0, 0.0},
    {TopicId::kGraspPlan, "grasp_plan", Reliability::kReliable, Durability::kTransientLocal, 1, 0.0, 0.0},
    {TopicId::kLoopStatistics, "loop_stats", Reliability::kBestEffort, Durability::kVolatile, 1, 3.0, 0.0},
    {TopicId::kHealth, "health", Reliability::kReliable, Durability::kTransientLocal, 1, 0.0, 3.0},
    // keep last 8 = messages::kGoalQueueCapacity: goals written back to back are all delivered
    {TopicId::kGoal, "goal", Reliability::kReliable, Durability::kVolatile, 8, 0.0, 0.0},
    {TopicId::kCommand, "command", Reliability::kReliable, Durability::kVolatile, 16, 0.0, 0.0},
    {TopicId::kCommandReply, "command_reply", Reliability::kReliable, Durability::kTransientLocal, 16, 0.0,
     0.0},
}};

/// The table row of `id`.
[[nodiscard]] constexpr const TopicQos& topic_qos(TopicId id) {
  return kTopicTable[static_cast<std::size_t>(id)];
}

/// prefix + "/" + suffix, e.g. "softgrasp/tissue_state".
[[nodiscard]] std::string topic_name(std::string_view prefix, const TopicQos& qos);

struct QosDeleter {
  void operator()(dds_qos_t* q) const noexcept { dds_delete_qos(q); }
};
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

/// The Cyclone QoS object for a row (used for topic, writer and reader alike).
[[nodiscard]] QosPtr make_qos(const TopicQos& qos);

}  // namespace softgrasp::dds
