#pragma once
// The queue and slot types between softgraspd's threads, named once: the
// loop (loop::LoopIo, the producer of state, transitions and replies) and the
// DDS bridge (dds::BridgeChannels, their consumer) use these aliases, so a
// capacity is changed in one place and the two sides cannot disagree.
// Capacities: enough for a publisher thread that falls behind by a few
// periods at 1 kHz (it drains every wake-up); a full queue drops the newest
// sample and the producer counts it (loop::LoopIoCounters).

#include <cstdint>

#include "softgrasp/messages/in_process_queue.hpp"
#include "softgrasp/messages/samples.hpp"

namespace softgrasp::messages {

inline constexpr std::uint32_t kTissueStateQueueCapacity = 64;
inline constexpr std::uint32_t kTransitionQueueCapacity = 64;
inline constexpr std::uint32_t kReplyQueueCapacity = 32;
inline constexpr std::uint32_t kPlanQueueCapacity = 4;
inline constexpr std::uint32_t kLoopStatisticsQueueCapacity = 16;
inline constexpr std::uint32_t kHealthQueueCapacity = 32;
/// Goals waiting for the planning thread (DDS command thread → planning);
/// ~100 KB each. A goal that finds it full is rejected at once ("busy").
inline constexpr std::uint32_t kGoalQueueCapacity = 8;

using TissueStateQueue = InProcessQueue<TissueState, kTissueStateQueueCapacity>;
using TransitionQueue = InProcessQueue<ModeTransition, kTransitionQueueCapacity>;
using ReplyQueue = InProcessQueue<CommandReply, kReplyQueueCapacity>;
using PlanQueue = InProcessQueue<GraspPlan, kPlanQueueCapacity>;
using LoopStatisticsQueue = InProcessQueue<LoopStatistics, kLoopStatisticsQueueCapacity>;
using HealthQueue = InProcessQueue<Health, kHealthQueueCapacity>;
using GoalQueue = InProcessQueue<Goal, kGoalQueueCapacity>;

}  // namespace softgrasp::messages
