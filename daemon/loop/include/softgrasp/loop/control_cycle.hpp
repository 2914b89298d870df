#pragma once
// ControlCycle: one tick of softgraspd's control loop as a plain method,
// step(const CycleInputs&, CycleOutputs&): no clock reads, no I/O, no heap
// allocation, no exceptions. Construction (setup) allocates and throws.
//
// Per tick (docs/loop.md has the full description and the mode table):
//   1. take the newest compliance snapshot (asynchronous mode) or refresh it
//      in-cycle every n ticks (synchronous mode);
//   2. classify the inputs: observation fresh and young enough? arms fresh,
//      fault-free? overruns? command ring refusing commands?
//   3. act on a new command / goal / plan (a reply for every command);
//   4. safety faults (engaged modes: arm stale/absent/faulted, persistent
//      overruns, command ring full) → kFault and hold;
//   5. the mode's work: approach at bounded speed then close; manipulate:
//      feature estimate → control QP for Δδ_g with step, displacement and
//      workspace bounds → scale for speed / displacement / predicted grasp
//      force → eq. 9 on the controller's model → absolute gripper target;
//   6. a gripper command for every arm and the TissueState sample.
//
// The controller's model is the scene's (corotational for the shipped
// scenes), its fixed nodes, features at the given feature nodes (the camera's
// key point ids are their mesh node tags) and the grasp nodes of one plan.
// A plan naming other grasp nodes needs a new ControlCycle (built off the
// loop thread by the daemon, swapped in while holding).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "softgrasp/config/cell_config.hpp"
#include "softgrasp/control/control_law.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/loop/compliance_snapshot.hpp"
#include "softgrasp/loop/compliance_updater.hpp"
#include "softgrasp/loop/cycle_io.hpp"
#include "softgrasp/loop/mode_machine.hpp"
#include "softgrasp/qp/settings.hpp"

namespace softgrasp::loop {

enum class ComplianceMode : std::uint8_t {
  /// Refactorise and recompute W/J in step() every `sync_every_ticks` ticks
  /// (tests, small meshes, low rates).
  kSynchronous,
  /// A ComplianceUpdater thread computes snapshots; step() takes the newest.
  kAsynchronous,
};

struct CycleConfig {
  double period_s = 0.002;  ///< loop period [s]: the motion bounds per tick come from it
  config::SafetyLimits safety;
  config::ControlSettings control;
  ComplianceMode compliance = ComplianceMode::kSynchronous;
  int sync_every_ticks = 1;            ///< synchronous mode: ticks between updates (≥ 1)
  double max_compliance_age_s = 0.5;   ///< older snapshot while manipulating → hold [s]
  double damping = 1e-3;               ///< ρ in the QP (dimensionless; control::Settings::damping)
  double approach_tolerance_m = 5e-4;  ///< arm within this of the grasp point → close [m]
  double grasp_timeout_s = 5.0;        ///< closing without kGrasped for this long → fault [s]
  ipc::Vec3 mesh_to_cell_m{};          ///< cell-frame position of the mesh origin (translation only) [m]
  qp::Settings qp{};
};

/// The cycle settings a cell config implies: period = 1 / loop_rate_hz,
/// safety and control as given, asynchronous compliance (what softgraspd
/// runs); the loop-only fields keep their defaults. Throws core::InputError
/// for a non-positive rate.
[[nodiscard]] CycleConfig cycle_config_from(const config::CellConfig& cell);

/// Which nodes the cycle's model uses (internal indices of the scene mesh).
struct CycleSetup {
  std::vector<fem::Index> grasp_nodes;    ///< one per arm (1..kMaxArms)
  std::vector<fem::Index> feature_nodes;  ///< empty: scene.feature_nodes
};

/// Cumulative counts (since construction) of what the safety layer did.
struct CycleCounters {
  std::uint64_t ticks = 0;
  std::uint64_t step_limited = 0, displacement_limited = 0, workspace_limited = 0, force_limited = 0;
  std::uint64_t hold_observation = 0, hold_compliance = 0;
  std::uint64_t compliance_swaps = 0, compliance_updates = 0;
  std::uint64_t commands_sent = 0;
  std::uint64_t qp_failures = 0;
};

class ControlCycle {
 public:
  /// Builds the controller's model (scene mesh, material and fixed nodes),
  /// the compliance engine, the QP and every buffer, and computes the first
  /// compliance snapshot at rest. Throws core::InputError / core::InputError.
  ControlCycle(const fem::Scene& scene, const CycleSetup& setup, const CycleConfig& config);
  ~ControlCycle();
  ControlCycle(const ControlCycle&) = delete;
  ControlCycle& operator=(const ControlCycle&) = delete;

  /// One tick. noexcept, allocation-free.
  void step(const CycleInputs& in, CycleOutputs& out) noexcept;

  [[nodiscard]] Mode mode() const noexcept { return mode_; }
  [[nodiscard]] const CycleCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const CycleConfig& config() const noexcept { return config_; }
  [[nodiscard]] int num_features() const noexcept { return static_cast<int>(features_.size()); }
  [[nodiscard]] int num_arms() const noexcept { return num_arms_; }
  /// Mesh node tags of the features (the key point ids) and of the grasps.
  [[nodiscard]] std::span<const std::uint32_t> feature_ids() const noexcept { return feature_ids_; }
  [[nodiscard]] std::span<const std::uint32_t> grasp_ids() const noexcept { return grasp_ids_; }
  [[nodiscard]] std::span<const fem::Index> grasp_nodes() const noexcept { return grasp_nodes_; }
  /// The grasp point of arm `a` at the model's current configuration, cell frame [m].
  [[nodiscard]] Eigen::Vector3d grasp_point_cell(int a) const noexcept;
  /// Controller model state (eq. 9 propagated), mesh frame [m].
  [[nodiscard]] const Eigen::Matrix3Xd& model_positions() const noexcept { return positions_; }
  /// Δλ_g accumulated by eq. 9 per arm: the grasp force the model predicts [N].
  [[nodiscard]] Eigen::Vector3d predicted_grasp_force(int a) const noexcept;
  /// Measured RMS feature error of the last frame [m] (-1 before the first).
  [[nodiscard]] double measured_rms_error() const noexcept { return measured_rms_; }
  /// Serial of the snapshot in use (ComplianceSnapshot::serial).
  [[nodiscard]] std::uint64_t snapshot_serial() const noexcept { return snapshot_->serial; }

  /// For the ComplianceUpdater (asynchronous mode). Allocates (setup).
  [[nodiscard]] ComplianceLink compliance_link();

 private:
  enum class ApproachPhase : std::uint8_t { kMoving, kClosing };

  // step() pieces (control_cycle.cpp)
  void begin_outputs_(const CycleInputs& in, CycleOutputs& out) noexcept;
  void read_observation_(const CycleInputs& in, CycleOutputs& out) noexcept;
  bool arms_ok_(const CycleInputs& in, messages::BoundedText* why) const noexcept;
  void handle_command_(const CycleInputs& in, CycleOutputs& out) noexcept;
  void handle_goal_(const CycleInputs& in, CycleOutputs& out) noexcept;
  void handle_plan_(const CycleInputs& in, CycleOutputs& out) noexcept;
  void check_faults_(const CycleInputs& in, CycleOutputs& out) noexcept;
  bool transition_(Event event, std::int64_t now_ns, CycleOutputs& out, const char* format, ...) noexcept
      __attribute__((format(printf, 5, 6)));
  void note_(std::int64_t now_ns, CycleOutputs& out, const char* format, ...) noexcept
      __attribute__((format(printf, 4, 5)));
  bool start_checks_(const CycleInputs& in, messages::BoundedText& why) const noexcept;
  void enter_approach_(const CycleInputs& in) noexcept;
  void approach_tick_(const CycleInputs& in, CycleOutputs& out) noexcept;
  void manipulate_tick_(const CycleInputs& in, CycleOutputs& out) noexcept;
  bool hold_check_(const CycleInputs& in, CycleOutputs& out) noexcept;
  void refresh_compliance_(const CycleInputs& in, CycleOutputs& out) noexcept;
  void write_commands_(const CycleInputs& in, CycleOutputs& out) noexcept;
  void fill_state_(const CycleInputs& in, CycleOutputs& out) noexcept;
  void reset_model_(std::int64_t now_ns) noexcept;
  // manipulation (control_law.cpp)
  bool control_step_(const CycleInputs& in, CycleOutputs& out) noexcept;
  void check_progress_(const CycleInputs& in, CycleOutputs& out) noexcept;

  enum class ArmCommand : std::uint8_t { kHold, kMove, kQuickStop };

  CycleConfig config_;
  std::unique_ptr<fem::Model> model_;
  std::vector<fem::ConstraintPoint> features_;
  std::vector<fem::ConstraintPoint> grasps_;
  std::vector<fem::Index> grasp_nodes_;
  std::vector<std::uint32_t> feature_ids_;
  std::vector<std::uint32_t> grasp_ids_;
  std::vector<std::pair<std::uint32_t, int>> id_to_feature_;  // sorted by id
  int num_arms_ = 0;
  double step_bound_m_ = 0.0;  // per tick, per arm (norm) [m]

  // model side
  std::unique_ptr<ComplianceEngine> engine_;
  ComplianceSnapshot sync_snapshot_;
  std::unique_ptr<ConfigurationExchange> configurations_;
  std::unique_ptr<SnapshotExchange> snapshots_;
  const ComplianceSnapshot* snapshot_ = nullptr;
  ModelConfiguration sync_config_;
  int ticks_since_update_ = 0;
  std::uint64_t last_published_config_tick_ = 0;  // tick of the newest configuration handed to the updater
  Eigen::Matrix3Xd positions_;                    // controller model x (mesh frame)
  Eigen::VectorXd dx_;                            // eq. 9 increment, num_dofs

  // the control law and its grasp state (position = setpoint, travel, Σ Δλ_g)
  std::unique_ptr<control::ControlLaw> law_;
  control::GraspState grasp_;
  Eigen::VectorXd error_;                 // δ_f^r − δ̂_f, 3 n_f (mesh frame)
  Eigen::VectorXd target_;                // δ_f^r, 3 n_f (mesh frame)
  Eigen::VectorXd measured_;              // last valid measurement per feature, 3 n_f (mesh frame)
  Eigen::VectorXd model_at_measurement_;  // model's feature positions when it was measured
  std::vector<std::uint8_t> measured_valid_;
  std::array<Eigen::Vector3d, kMaxArms> setpoint_{};        // commanded gripper position, cell frame
  std::array<Eigen::Vector3d, kMaxArms> grasp_at_close_{};  // setpoint when the grasp closed, cell frame
  std::array<Eigen::Vector3d, kMaxArms> approach_target_{};
  std::array<ipc::Quaternion, kMaxArms> orientation_{};  // held through the task (position control only)

  // mode machine
  Mode mode_ = Mode::kIdle;
  Mode paused_from_ = Mode::kManipulating;
  ApproachPhase approach_phase_ = ApproachPhase::kMoving;
  std::int64_t closing_since_ns_ = 0;
  bool goal_set_ = false;
  bool plan_accepted_ = false;
  std::uint64_t plan_request_id_ = 0;
  std::uint64_t goal_request_id_ = 0;
  std::uint64_t last_command_seq_ = 0, last_goal_seq_ = 0, last_plan_seq_ = 0;
  std::uint64_t last_command_drops_ = 0;
  std::uint64_t last_frame_id_ = 0;
  bool have_frame_ = false;
  bool observation_ok_ = false;
  bool holding_observation_ = false, holding_compliance_ = false;
  bool quick_stop_pending_ = false;
  ArmCommand arm_command_ = ArmCommand::kHold;
  ipc::GripperAction gripper_action_ = ipc::GripperAction::kKeep;
  std::uint64_t command_sequence_ = 0;
  double measured_rms_ = -1.0;
  double best_rms_ = 0.0, window_start_best_ = 0.0, window_elapsed_s_ = 0.0;
  std::uint64_t step_ = 0;
  CycleCounters counters_;
};

}  // namespace softgrasp::loop
