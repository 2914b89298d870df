#pragma once
// Compile-time binding of each topic: daemon sample, C wire type, wire
// buffer, descriptor and QoS row. Writer<T>/Reader<T> take one of these.

#include "softgrasp/dds/conversions.hpp"
#include "softgrasp/dds/topic_qos.hpp"

namespace softgrasp::dds {

#define SOFTGRASP_DDS_TOPIC(Name, SampleT, WireT, CType, Id)                             \
  struct Name {                                                                          \
    using Sample = SampleT;                                                              \
    using Wire = WireT;                                                                  \
    using CSample = CType;                                                               \
    static constexpr TopicId kId = Id;                                                   \
    static const dds_topic_descriptor_t* descriptor() noexcept { return &CType##_desc; } \
  }

SOFTGRASP_DDS_TOPIC(TissueStateTopic, messages::TissueState, TissueStateWire, softgrasp_msg_TissueState,
                    TopicId::kTissueState);
SOFTGRASP_DDS_TOPIC(ModeTransitionTopic, messages::ModeTransition, ModeTransitionWire,
                    softgrasp_msg_ModeTransition, TopicId::kModeTransition);
SOFTGRASP_DDS_TOPIC(GraspPlanTopic, messages::GraspPlan, GraspPlanWire, softgrasp_msg_GraspPlan,
                    TopicId::kGraspPlan);
SOFTGRASP_DDS_TOPIC(LoopStatisticsTopic, messages::LoopStatistics, LoopStatisticsWire,
                    softgrasp_msg_LoopStatistics, TopicId::kLoopStatistics);
SOFTGRASP_DDS_TOPIC(HealthTopic, messages::Health, HealthWire, softgrasp_msg_Health, TopicId::kHealth);
SOFTGRASP_DDS_TOPIC(GoalTopic, messages::Goal, GoalWire, softgrasp_msg_Goal, TopicId::kGoal);
SOFTGRASP_DDS_TOPIC(CommandTopic, messages::Command, CommandWire, softgrasp_msg_Command, TopicId::kCommand);
SOFTGRASP_DDS_TOPIC(CommandReplyTopic, messages::CommandReply, CommandReplyWire, softgrasp_msg_CommandReply,
                    TopicId::kCommandReply);

#undef SOFTGRASP_DDS_TOPIC

}  // namespace softgrasp::dds
