#include "softgrasp/config/cell_config_loader.hpp"

#include <fmt/format.h>

#include <array>
#include <map>
#include <optional>
#include <vector>

#include "softgrasp/core/enum_names.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/core/text.hpp"
#include "softgrasp/core/yaml_reader.hpp"
#include "softgrasp/ipc/segment_name.hpp"
#include "softgrasp/messages/samples.hpp"
#include "softgrasp/planner/choices.hpp"

namespace softgrasp::config {
namespace {

namespace fs = std::filesystem;
using config::CellConfig;
using core::YamlReader;

constexpr double kMaxCellCoordinate_m = 10.0;  ///< |x|, |y|, |z| of a position in the cell frame
constexpr double kMinLoopRate_hz = 1.0;
constexpr double kMaxLoopRate_hz = 10000.0;
constexpr double kMinStatsPeriod_s = 0.01;
/// Longest topic prefix: `<prefix>/mode_transition` stays under the 256
/// characters that DDS implementations accept as a topic name.
constexpr std::size_t kMaxTopicPrefix = 200;

/// A path relative to the cell file's directory (absolute paths stay), which must exist.
std::string existing_path(const YamlReader& r, const YAML::Node& n, const std::string& key,
                          const fs::path& cell, std::string_view what) {
  const std::string given = r.text(n, key, what);
  fs::path p(given);
  if (p.is_relative()) p = cell.parent_path() / p;
  p = fs::absolute(p).lexically_normal();
  // The path comes from the file: raw bytes are escaped in the message.
  if (const auto why = core::not_a_regular_file(p)) {
    r.fail(key, n,
           fmt::format("{} '{}': {} (resolved to {})", what, core::escaped(given), core::escaped(*why),
                       core::escaped(p.string())));
  }
  return p.string();
}

/// A position in the cell [m]: each coordinate within kMaxCellCoordinate_m.
void read_vec3(const YamlReader& r, const YAML::Node& n, const std::string& key, double (&out)[3]) {
  if (!n.IsSequence() || n.size() != 3) {
    r.fail(key, n, fmt::format("expected 3 numbers [x, y, z] (m), got {}", YamlReader::describe(n)));
  }
  for (std::size_t i = 0; i < 3; ++i) {
    out[i] = r.number_in(n[i], fmt::format("{}[{}]", key, i), -kMaxCellCoordinate_m, kMaxCellCoordinate_m,
                         "m (a robot cell)");
  }
}

std::vector<std::string> channel_list(const YamlReader& r, const YAML::Node& n, const std::string& key) {
  const std::string what = fmt::format("a list of 1 to {} channel names (one per arm)", messages::kMaxArms);
  std::vector<std::string> out;
  if (n.IsScalar()) {
    out.push_back(r.text(n, key, what));
  } else if (n.IsSequence() && n.size() >= 1 && n.size() <= messages::kMaxArms) {
    for (std::size_t i = 0; i < n.size(); ++i)
      out.push_back(r.text(n[i], fmt::format("{}[{}]", key, i), "a channel name"));
  } else {
    r.fail(key, n, fmt::format("expected {}, got {}", what, YamlReader::describe(n)));
  }
  return out;
}

void parse_channels(const YamlReader& r, const YAML::Node& n, config::ChannelNames& c) {
  const auto e =
      r.entries(n, "channels", {"key_points", "cloud", "arm_state", "gripper_command", "shm_group"});
  if (auto it = e.find("key_points"); it != e.end())
    c.key_points = r.text(it->second, "channels.key_points", "a channel name");
  if (auto it = e.find("cloud"); it != e.end())
    c.cloud = r.text(it->second, "channels.cloud", "a channel name");
  if (auto it = e.find("arm_state"); it != e.end())
    c.arm_state = channel_list(r, it->second, "channels.arm_state");
  if (auto it = e.find("gripper_command"); it != e.end()) {
    c.gripper_command = channel_list(r, it->second, "channels.gripper_command");
  }
  if (c.arm_state.size() != c.gripper_command.size()) {
    r.fail("channels.gripper_command", e.contains("gripper_command") ? e.at("gripper_command") : n,
           fmt::format("expected one gripper command channel per arm state channel ({}), got {}",
                       c.arm_state.size(), c.gripper_command.size()));
  }
  if (auto it = e.find("shm_group"); it != e.end()) {
    c.shm_group = r.text_or_empty(it->second, "channels.shm_group", "a group name or ''");
  }
}

/// Every channel name makes a valid shm segment name with the cell's name
/// (ipc::segment_name: the rules the daemon opens them with), and no two
/// channels share one (two producers on one segment would conflict).
void check_channel_names(const YamlReader& r, const std::map<std::string, YAML::Node>& top,
                         const CellConfig& cell) {
  const config::ChannelNames& c = cell.channels;
  const YAML::Node root_at = top.contains("channels") ? top.at("channels") : YAML::Node();
  const auto node_of = [&](const std::string& key, std::optional<std::size_t> index) {
    if (!root_at.IsMap() || !root_at[key]) return root_at;
    const YAML::Node n = root_at[key];
    return index && n.IsSequence() ? n[*index] : n;
  };
  const auto where = [](const std::string& key, std::optional<std::size_t> index) {
    return index ? fmt::format("channels.{}[{}]", key, *index) : fmt::format("channels.{}", key);
  };
  try {
    (void)ipc::segment_name(cell.name, "x");
  } catch (const core::InputError& e) {
    r.fail("name", top.contains("name") ? top.at("name") : YAML::Node(),
           fmt::format("expected a cell name of [A-Za-z0-9_-] (it names the shm channels; {}), got {}",
                       e.what(), core::quote_token(cell.name)));
  }
  struct Named {
    std::string key;
    std::optional<std::size_t> index;
    const std::string* value;
  };
  std::vector<Named> all{{"key_points", std::nullopt, &c.key_points}, {"cloud", std::nullopt, &c.cloud}};
  for (std::size_t a = 0; a < c.arm_state.size(); ++a) all.push_back({"arm_state", a, &c.arm_state[a]});
  for (std::size_t a = 0; a < c.gripper_command.size(); ++a)
    all.push_back({"gripper_command", a, &c.gripper_command[a]});
  for (std::size_t i = 0; i < all.size(); ++i) {
    const Named& ch = all[i];
    try {
      (void)ipc::segment_name(cell.name, *ch.value);
    } catch (const core::InputError& e) {
      r.fail(where(ch.key, ch.index), node_of(ch.key, ch.index),
             fmt::format("expected a channel name of [A-Za-z0-9_-] that fits the shm name limit with the "
                         "cell name ({}), got {}",
                         e.what(), core::quote_token(*ch.value)));
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (*all[j].value == *ch.value) {
        r.fail(where(ch.key, ch.index), node_of(ch.key, ch.index),
               fmt::format("expected a channel name of its own, got {}, which {} uses too",
                           core::quote_token(*ch.value), where(all[j].key, all[j].index)));
      }
    }
  }
}

void parse_safety(const YamlReader& r, const YAML::Node& n, config::SafetyLimits& s) {
  const auto e = r.entries(
      n, "safety",
      {"max_gripper_speed_m_s", "max_step_m", "max_displacement_m", "workspace_min_m", "workspace_max_m",
       "max_grasp_force_n", "observation_timeout_s", "arm_state_timeout_s", "max_consecutive_overruns"});
  const auto in = [&](const char* key, double& out, double lo, double hi, std::string_view unit) {
    if (auto it = e.find(key); it != e.end())
      out = r.number_in(it->second, fmt::format("safety.{}", key), lo, hi, unit);
  };
  in("max_gripper_speed_m_s", s.max_gripper_speed_m_s, 1e-4, 1.0, "m/s");
  in("max_step_m", s.max_step_m, 0.0, 0.01, "m (0: speed x period)");
  in("max_displacement_m", s.max_displacement_m, 1e-4, 0.5, "m");
  if (auto it = e.find("workspace_min_m"); it != e.end())
    read_vec3(r, it->second, "safety.workspace_min_m", s.workspace_min_m);
  if (auto it = e.find("workspace_max_m"); it != e.end())
    read_vec3(r, it->second, "safety.workspace_max_m", s.workspace_max_m);
  for (int i = 0; i < 3; ++i) {
    if (!(s.workspace_min_m[i] < s.workspace_max_m[i])) {
      const YAML::Node at = e.contains("workspace_max_m") ? e.at("workspace_max_m") : n;
      r.fail("safety.workspace_max_m", at,
             fmt::format("expected workspace_max_m > workspace_min_m on every axis, axis {}: {} <= {}",
                         "xyz"[i], s.workspace_max_m[i], s.workspace_min_m[i]));
    }
  }
  in("max_grasp_force_n", s.max_grasp_force_n, 1e-3, 100.0, "N");
  in("observation_timeout_s", s.observation_timeout_s, 1e-3, 10.0, "s");
  in("arm_state_timeout_s", s.arm_state_timeout_s, 1e-3, 10.0, "s");
  if (auto it = e.find("max_consecutive_overruns"); it != e.end()) {
    s.max_consecutive_overruns =
        static_cast<std::uint32_t>(r.integer_in(it->second, "safety.max_consecutive_overruns", 1, 1000000));
  }
}

void parse_control(const YamlReader& r, const YAML::Node& n, config::ControlSettings& c) {
  const auto e = r.entries(n, "control",
                           {"convergence_tolerance_m", "stall_window_s", "stall_min_decrease",
                            "approach_speed_m_s", "default_method", "linearisation"});
  if (auto it = e.find("convergence_tolerance_m"); it != e.end()) {
    c.convergence_tolerance_m = r.number_in(it->second, "control.convergence_tolerance_m", 1e-6, 0.1, "m");
  }
  if (auto it = e.find("stall_window_s"); it != e.end())
    c.stall_window_s = r.number_in(it->second, "control.stall_window_s", 0.1, 600.0, "s");
  if (auto it = e.find("stall_min_decrease"); it != e.end()) {
    c.stall_min_decrease = r.number(it->second, "control.stall_min_decrease");
    if (!(c.stall_min_decrease >= 0.0 && c.stall_min_decrease < 1.0)) {
      r.fail("control.stall_min_decrease", it->second,
             fmt::format("expected a relative decrease in [0, 1), got {}", c.stall_min_decrease));
    }
  }
  if (auto it = e.find("approach_speed_m_s"); it != e.end()) {
    c.approach_speed_m_s = r.number_in(it->second, "control.approach_speed_m_s", 1e-4, 1.0, "m/s");
  }
  if (auto it = e.find("default_method"); it != e.end()) {
    c.default_method = r.choice(it->second, "control.default_method", planner::kGraspMethodNames,
                                planner::parse_grasp_method);
  }
  if (auto it = e.find("linearisation"); it != e.end()) {
    c.linearisation = r.choice(it->second, "control.linearisation", planner::kLinearisationNames,
                               planner::parse_linearisation);
  }
}

void parse_realtime(const YamlReader& r, const YAML::Node& n, rt::RealtimeSettings& rt) {
  const auto e = r.entries(
      n, "realtime",
      {"policy", "priority", "cpu", "mlockall", "factorization_priority", "spin_before_release_us"});
  if (auto it = e.find("policy"); it != e.end()) {
    rt.policy = r.choice(it->second, "realtime.policy", rt::kRealtimePolicyNames, rt::parse_realtime_policy);
  }
  if (auto it = e.find("priority"); it != e.end()) {
    rt.priority = static_cast<int>(r.integer_in(it->second, "realtime.priority", 1, 99));
  }
  if (auto it = e.find("cpu"); it != e.end()) {
    rt.cpu = static_cast<int>(r.integer_in(it->second, "realtime.cpu", -1, 1023));
  }
  if (auto it = e.find("mlockall"); it != e.end()) rt.mlockall = r.boolean(it->second, "realtime.mlockall");
  if (auto it = e.find("factorization_priority"); it != e.end()) {
    rt.factorization_priority =
        static_cast<int>(r.integer_in(it->second, "realtime.factorization_priority", 0, 98));
  }
  if (auto it = e.find("spin_before_release_us"); it != e.end()) {
    rt.spin_before_release_us =
        static_cast<int>(r.integer_in(it->second, "realtime.spin_before_release_us", 0, 1'000'000));
  }
  if (rt.factorization_priority >= rt.priority) {
    const YAML::Node at = e.contains("factorization_priority") ? e.at("factorization_priority") : n;
    r.fail("realtime.factorization_priority", at,
           fmt::format("expected a priority below the loop's (realtime.priority = {}) or 0, got {}",
                       rt.priority, rt.factorization_priority));
  }
}

void parse_dds(const YamlReader& r, const YAML::Node& n, const fs::path& cell, config::DdsSettings& d) {
  const auto e = r.entries(n, "dds", {"config_file", "domain_id", "topic_prefix", "stats_period_s"});
  if (auto it = e.find("config_file"); it != e.end()) {
    d.config_file = existing_path(r, it->second, "dds.config_file", cell, "Cyclone DDS XML file");
  }
  if (auto it = e.find("domain_id"); it != e.end()) {
    d.domain_id = static_cast<std::uint32_t>(r.integer_in(it->second, "dds.domain_id", 0, 230));
  }
  if (auto it = e.find("topic_prefix"); it != e.end()) {
    d.topic_prefix = r.text(it->second, "dds.topic_prefix", "a topic prefix");
    if (const std::string why = topic_prefix_problem(d.topic_prefix); !why.empty())
      r.fail("dds.topic_prefix", it->second, why);
  }
  if (auto it = e.find("stats_period_s"); it != e.end()) {
    // Cyclone gets 3 x this as the loop_stats deadline: a deadline of ~0
    // keeps its timed-event thread busy forever (and dds_delete with it).
    d.stats_period_s = r.number_in(it->second, "dds.stats_period_s", kMinStatsPeriod_s, 3600.0, "s");
  }
}

CellConfig parse(std::string_view yaml_text, const fs::path& path) {
  const YamlReader r(path.string());
  const YAML::Node root = r.parse(yaml_text);
  if (!root.IsDefined() || root.IsNull()) r.fail("(top level)", "empty file (expected at least 'scene:')");
  const auto e = r.entries(root, "",
                           {"name", "description", "scene", "loop_rate_hz", "mesh_origin_in_cell_m",
                            "channels", "safety", "control", "realtime", "dds"});
  CellConfig c;
  c.source_file = path.string();
  c.name = path.stem().string();
  if (auto it = e.find("name"); it != e.end()) c.name = r.text(it->second, "name", "a cell name");
  if (auto it = e.find("description"); it != e.end())
    c.description = r.text_or_empty(it->second, "description", "text");
  if (!e.contains("scene")) r.fail("scene", root, "missing (expected the scene YAML, relative to this file)");
  c.scene_file = existing_path(r, e.at("scene"), "scene", path, "scene file");
  if (auto it = e.find("loop_rate_hz"); it != e.end()) {
    c.loop_rate_hz = r.number_in(it->second, "loop_rate_hz", kMinLoopRate_hz, kMaxLoopRate_hz, "Hz");
  }
  if (auto it = e.find("mesh_origin_in_cell_m"); it != e.end())
    read_vec3(r, it->second, "mesh_origin_in_cell_m", c.mesh_origin_in_cell_m);
  if (auto it = e.find("channels"); it != e.end()) parse_channels(r, it->second, c.channels);
  if (auto it = e.find("safety"); it != e.end()) parse_safety(r, it->second, c.safety);
  if (auto it = e.find("control"); it != e.end()) parse_control(r, it->second, c.control);
  if (auto it = e.find("realtime"); it != e.end()) {
    parse_realtime(r, it->second, c.realtime);
    // Spinning a whole period would never sleep: one CPU at 100 %.
    const double period_us = 1e6 / c.loop_rate_hz;
    if (c.realtime.spin_before_release_us > 0 && c.realtime.spin_before_release_us >= 0.5 * period_us) {
      r.fail("realtime.spin_before_release_us", it->second["spin_before_release_us"],
             fmt::format("expected less than half the loop period ({:.0f} us at loop_rate_hz = {}), got {}",
                         0.5 * period_us, c.loop_rate_hz, c.realtime.spin_before_release_us));
    }
  }
  if (auto it = e.find("dds"); it != e.end()) parse_dds(r, it->second, path, c.dds);
  check_channel_names(r, e, c);
  return c;
}

}  // namespace

std::string topic_prefix_problem(std::string_view prefix) {
  const auto got = [&] {
    // Quoted with raw bytes escaped: the prefix may be anything a file held.
    return prefix.size() > 40
               ? fmt::format("{}... ({} characters)", core::quote_token(prefix.substr(0, 40)), prefix.size())
               : core::quote_token(prefix);
  };
  constexpr std::string_view kRule =
      "a topic prefix of letters, digits, '_' and '/' between path parts (not first or last, never two in a "
      "row), not starting with a digit";
  if (prefix.empty()) return fmt::format("expected {}, got nothing", kRule);
  if (prefix.size() > kMaxTopicPrefix) {
    return fmt::format("expected a topic prefix of at most {} characters, got {}", kMaxTopicPrefix, got());
  }
  const auto letter = [](char ch) {
    return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || ch == '_';
  };
  const auto digit = [](char ch) { return ch >= '0' && ch <= '9'; };
  for (std::size_t i = 0; i < prefix.size(); ++i) {
    const char ch = prefix[i];
    const bool ok =
        letter(ch) || digit(ch) || (ch == '/' && i > 0 && i + 1 < prefix.size() && prefix[i + 1] != '/');
    if (!ok) return fmt::format("expected {}, got {}", kRule, got());
  }
  if (digit(prefix.front())) return fmt::format("expected {}, got {}", kRule, got());
  return {};
}

CellConfig load_cell_config(const fs::path& path) {
  return parse(core::read_file(path, "cell config", core::YamlReader::kMaxBytes), path);
}

CellConfig parse_cell_config(std::string_view yaml_text, const fs::path& path) {
  return parse(yaml_text, path);
}

}  // namespace softgrasp::config
