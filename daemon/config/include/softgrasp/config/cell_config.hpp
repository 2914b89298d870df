#pragma once
// The cell configuration softgraspd runs with (`softgraspd --config cell.yaml`),
// as plain aggregates. The YAML loader (daemon/rt, cell_config_loader) fills
// and validates them; the loop, the DDS bridge and the realtime setup read
// them. Defaults are the values a mock cell runs with.

#include <cstdint>
#include <string>
#include <vector>

#include "softgrasp/planner/choices.hpp"
#include "softgrasp/rt/realtime_settings.hpp"

namespace softgrasp::config {

/// Safety limits the loop enforces every tick (never skipped silently).
struct SafetyLimits {
  double max_gripper_speed_m_s = 0.01;          ///< |commanded velocity| bound [m/s]
  double max_step_m = 0.0;                      ///< per-tick displacement bound [m]; 0: speed × period
  double max_displacement_m = 0.05;             ///< |gripper - grasp point at closing| bound [m]
  double workspace_min_m[3] = {-1, -1, -1};     ///< workspace box, cell frame [m]
  double workspace_max_m[3] = {1, 1, 1};        ///< [m]
  double max_grasp_force_n = 5.0;               ///< bound on the predicted grasp force |λ_g| [N]
  double observation_timeout_s = 0.1;           ///< older observation → hold [s]
  double arm_state_timeout_s = 0.05;            ///< older arm state → fault [s]
  std::uint32_t max_consecutive_overruns = 10;  ///< more in a row → fault
};

struct ControlSettings {
  double convergence_tolerance_m = 1e-3;  ///< e_f below this → converged [m]
  double stall_window_s = 2.0;            ///< no decrease of e_f over this window → stalled [s]
  double stall_min_decrease = 0.01;       ///< relative decrease that counts as progress
  double approach_speed_m_s = 0.02;       ///< gripper speed while approaching [m/s]
  /// Grasp selection method of a goal that names none.
  planner::GraspMethod default_method = planner::GraspMethod::kExact;
  /// Where the planner linearises W: at rest (the paper's) or the secant
  /// (docs/planner.md, "Linearisation"; for large deformations, 30-150 ms).
  planner::Linearisation linearisation = planner::Linearisation::kRest;
};

struct ChannelNames {
  std::string key_points = "keypoints";
  std::string cloud = "cloud";
  std::vector<std::string> arm_state = {"arm_state"};              ///< one per arm
  std::vector<std::string> gripper_command = {"gripper_command"};  ///< one per arm
  std::string shm_group;  ///< group owning the segments ("" = the process's group)
};

struct DdsSettings {
  std::string config_file;  ///< Cyclone XML (CYCLONEDDS_URI); relative to the cell file
  std::uint32_t domain_id = 0;
  std::string topic_prefix = "softgrasp";
  double stats_period_s = 1.0;  ///< loop statistics / health publication period [s]
};

struct CellConfig {
  std::string source_file;  ///< the YAML this came from (for messages)
  std::string scene_file;   ///< scene YAML, relative paths resolved against the cell file
  double loop_rate_hz = 500.0;
  /// Where the mesh's origin is in the cell frame [m] (mesh axes = cell
  /// axes: a translation). Goals, observations, commands and the workspace
  /// box are in the cell frame; the FE model in the mesh's.
  double mesh_origin_in_cell_m[3] = {0.0, 0.0, 0.0};
  ChannelNames channels;
  SafetyLimits safety;
  ControlSettings control;
  rt::RealtimeSettings realtime;
  DdsSettings dds;
  std::string name;         ///< `name`, or the cell file's stem (logs, STATUS=)
  std::string description;  ///< `description`, or empty
};

}  // namespace softgrasp::config
