#pragma once
// PlanningWorker: softgraspd's non-RT planning thread (docs/daemon.md).
//
//  - Goal (the bridge's goal queue, in arrival order; cell frame). Taken
//    only while the cell is idle or planned; in any other mode rejected at
//    once with the mode and what to do (stop / reset). Key points: mapped to
//    feature nodes (planner::key_point_target, closest vertex). A point
//    cloud (key_point_count == 0): the FE model registered onto it at rest
//    (planner::cloud_target, no ICP), the target read at the scene's
//    feature nodes, which the camera reports as key points. Rejected
//    (CommandReply with the goal's request id, saying what was wrong) when it
//    has neither, the wrong arm count or method, a bad cloud (too many or
//    too few points, NaN, far from the organ) or the planner refuses it
//    (a key point off the surface, a registration that does not fit).
//    Accepted: a new cycle whose features are the goal's (grasp placeholder:
//    the first candidates) is handed to the loop with the goal in feature
//    order and its reply "goal accepted: ..." (sent by the loop when the
//    cycle is in use), and the goal is kept. A bundle the loop refuses or
//    that is superseded before it is taken is answered as rejected.
//  - Plan request (the loop's cycle accepted a `plan` command): grasp
//    selection for the kept goal with its method (default: the cell's
//    control.default_method), the GraspPlan published through the bridge,
//    and a new cycle for the chosen grasp nodes handed to the loop with the
//    goal and the plan.
//  - Deletes the bundles the loop retired.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "cycle_bundle.hpp"
#include "softgrasp/config/cell_config.hpp"
#include "softgrasp/dds/bridge.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/loop/control_cycle.hpp"
#include "softgrasp/planner/choices.hpp"
#include "softgrasp/planner/targets.hpp"

namespace softgrasp::daemon {

class PlanningWorker {
 public:
  PlanningWorker(const config::CellConfig& config, const fem::Scene& scene,
                 const loop::CycleConfig& cycle_config, CycleExchange& exchange,
                 dds::BridgeChannels& channels);
  ~PlanningWorker();
  PlanningWorker(const PlanningWorker&) = delete;
  PlanningWorker& operator=(const PlanningWorker&) = delete;

  void start();
  void stop() noexcept;

  /// The cycle softgraspd starts with: scene features, the first candidates as grasps.
  [[nodiscard]] std::unique_ptr<CycleBundle> initial_bundle();
  /// Its setup (throws core::InputError if the scene has fewer candidates than arms).
  [[nodiscard]] static loop::CycleSetup initial_setup(const fem::Scene& scene, int arms);

 private:
  void run_() noexcept;
  void poll_once_();
  void on_goal_(const messages::Goal& goal);
  /// A cloud goal's FeatureTarget (registration at rest, the scene's
  /// features) into `target`; the rejection reason if it cannot be made.
  [[nodiscard]] std::string cloud_target_(const messages::Goal& goal, planner::FeatureTarget& target) const;
  void on_plan_request_(std::uint64_t request_id, std::uint64_t goal_id);
  /// Answers a bundle that never came into use (refused by the loop, or
  /// replaced while pending) and deletes it.
  void drop_(std::unique_ptr<CycleBundle> bundle, const std::string& why);
  void hand_over_(std::unique_ptr<CycleBundle> bundle);
  void reply_(std::uint64_t request_id, bool accepted, const std::string& text) noexcept;

  const config::CellConfig& config_;
  const fem::Scene& scene_;
  loop::CycleConfig cycle_config_;
  /// The mesh's origin in the cell frame (cycle_config_.mesh_to_cell_m):
  /// goals arrive in the cell frame, the planner works in the mesh's.
  Eigen::Vector3d mesh_origin_;
  CycleExchange& exchange_;
  dds::BridgeChannels& channels_;
  int num_arms_;

  // planning thread only
  std::uint64_t plan_requests_seen_ = 0;
  std::uint64_t next_serial_ = 1;
  struct KeptGoal {
    std::uint64_t request_id = 0;
    int arms = 1;
    planner::GraspMethod method = planner::GraspMethod::kExact;
    planner::FeatureTarget target;
    std::vector<fem::Index> feature_nodes;
    std::unique_ptr<messages::Goal> in_feature_order;
  };
  /// The last goals accepted (newest last), by request id: a plan request
  /// names the goal of the cycle that asked (a newer one may be pending).
  std::vector<KeptGoal> goals_;
  static constexpr std::size_t kKeptGoals = 4;

  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace softgrasp::daemon
