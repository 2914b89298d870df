#pragma once
// Loads and validates a cell config (config/cells/*.yaml; docs/daemon.md has
// every key, its default and unit):
//
//   name: mock_liver                      # optional, default: the file's stem
//   description: ...                      # optional
//   scene: ../scenes/liver.yaml           # required; relative to the cell file
//   loop_rate_hz: 500                     # (0, 10000] Hz
//   channels: {key_points, cloud, arm_state: [..], gripper_command: [..], shm_group}
//   safety:   {max_gripper_speed_m_s, max_step_m, max_displacement_m,
//              workspace_min_m: [x, y, z], workspace_max_m: [x, y, z],
//              max_grasp_force_n, observation_timeout_s, arm_state_timeout_s,
//              max_consecutive_overruns}
//   control:  {convergence_tolerance_m, stall_window_s, stall_min_decrease,
//              approach_speed_m_s, default_method, linearisation}
//   realtime: {policy: enforce|best_effort, priority, cpu, mlockall, factorization_priority}
//   dds:      {config_file, domain_id, topic_prefix, stats_period_s}
//
// Every violation is a core::InputError naming the file, the key path and the
// expected form. Unknown and duplicate keys are errors (a typo must not
// silently leave a default in force). Missing keys take the defaults of
// config::CellConfig. Every number has a plausible range (docs/daemon.md);
// channel names must make valid, distinct shm segment names with the cell's
// name. `scene` and `dds.config_file` are resolved against
// the cell file's directory and must exist.

#include <filesystem>
#include <string>
#include <string_view>

#include "softgrasp/config/cell_config.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::config {

/// Reads and validates `path`. Throws core::InputError.
[[nodiscard]] config::CellConfig load_cell_config(const std::filesystem::path& path);

/// Why `prefix` cannot be a dds.topic_prefix ("" if it can): letters,
/// digits and '_', '/' only between path parts, not starting with a digit,
/// at most 200 characters (topic names are `<prefix>/<topic>`). The CLI's
/// --prefix takes the same rule.
[[nodiscard]] std::string topic_prefix_problem(std::string_view prefix);

/// The same from YAML text; `path` names the config in messages and anchors
/// relative paths (it need not exist, the files it names must).
[[nodiscard]] config::CellConfig parse_cell_config(std::string_view yaml_text,
                                                   const std::filesystem::path& path);

}  // namespace softgrasp::config
