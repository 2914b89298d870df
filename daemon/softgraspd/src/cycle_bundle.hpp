#pragma once
// A ControlCycle with what it must be shown once (its goal in feature order,
// its plan) and its ComplianceUpdater, and the lock-free hand-over of such
// bundles between the planning thread (builds, and deletes retired ones) and
// the loop thread (swaps one in while holding). A plan naming other grasp
// nodes, or a goal naming other features, needs a new cycle
// (control_cycle.hpp): that is why bundles exist.
//
// Ownership: whoever obtains a pointer from an atomic exchange owns it. The
// loop never deletes (no deallocation on the RT thread): it parks the
// replaced bundle in `retired`, and only swaps while `retired` is empty.
//
// Nothing is applied later than the operator was told: the loop takes a
// pending bundle at its next tick if the cycle in use is idle or planned
// (then it sends the bundle's reply, "goal accepted", itself), and refuses
// it otherwise (parks it in `refused`; the planning thread answers "goal
// rejected: the cell is in mode X now" and deletes it). A pending bundle
// replaced before the loop saw it is answered as superseded.

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/loop/compliance_updater.hpp"
#include "softgrasp/loop/control_cycle.hpp"
#include "softgrasp/messages/in_process_queue.hpp"
#include "softgrasp/messages/samples.hpp"

namespace softgrasp::daemon {

struct CycleBundle {
  /// What made this bundle: its reply and its refusal say so.
  enum class Origin : std::uint8_t { kInitial, kGoal, kPlan };

  std::uint64_t serial = 0;
  Origin origin = Origin::kInitial;
  std::uint64_t request_id = 0;  ///< the goal's, or the plan command's
  bool has_reply = false;
  messages::CommandReply reply;  ///< the loop sends it when it swaps this bundle in
  /// Set by the loop when it refuses the bundle: the mode it was in.
  messages::Mode refused_in = messages::Mode::kIdle;
  std::unique_ptr<loop::ControlCycle> cycle;
  std::unique_ptr<loop::ComplianceUpdater> updater;  // declared after the cycle: destroyed first
  std::unique_ptr<messages::Goal> goal;              // feature order; null: none
  std::unique_ptr<messages::GraspPlan> plan;         // null: none
  ~CycleBundle() {
    if (updater) updater->stop();
  }
};

/// Builds a bundle (allocates, throws core::InputError / core::InputError)
/// and starts its updater thread at `factorization_priority` (best effort).
[[nodiscard]] std::unique_ptr<CycleBundle> make_bundle(const fem::Scene& scene, const loop::CycleSetup& setup,
                                                       const loop::CycleConfig& config,
                                                       const rt::RealtimeSettings& realtime,
                                                       std::uint64_t serial);

struct CycleExchange {
  std::atomic<CycleBundle*> pending{nullptr};  ///< planning → loop
  std::atomic<CycleBundle*> retired{nullptr};  ///< loop → planning (to delete)
  std::atomic<CycleBundle*> refused{nullptr};  ///< loop → planning (to answer and delete)
  /// The mode of the cycle in use (loop → any thread; a messages::Mode).
  std::atomic<std::uint8_t> mode{0};
  /// Loop → planning: "plan the goal" (ControlCycle set flags::kPlanRequested).
  std::atomic<std::uint64_t> plan_requests{0};
  std::atomic<std::uint64_t> plan_request_id{0};
  /// The request id of the goal the requesting cycle holds (0: none).
  std::atomic<std::uint64_t> plan_request_goal{0};
  /// Planning → loop: replies the planning thread owes (goal rejected,
  /// planning failed, a bundle refused or superseded); the loop forwards
  /// them at once, being the replies queue's one producer.
  messages::InProcessQueue<messages::CommandReply, 16> replies;

  ~CycleExchange() {
    delete pending.exchange(nullptr);
    delete retired.exchange(nullptr);
    delete refused.exchange(nullptr);
  }
};

}  // namespace softgrasp::daemon
