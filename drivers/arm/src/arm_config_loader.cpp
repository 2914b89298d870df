#include "softgrasp/arm/arm_config_loader.hpp"

#include <fmt/format.h>
#include <net/if.h>

#include <cmath>
#include <numbers>
#include <set>

#include "softgrasp/core/enum_names.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/core/text.hpp"
#include "softgrasp/core/yaml_reader.hpp"
#include "softgrasp/ipc/segment_name.hpp"

namespace softgrasp::arm {
namespace {

using core::YamlReader;
namespace fs = std::filesystem;

constexpr std::array<std::string_view, 2> kBackendNames{"socketcan", "mock"};
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kMaxCoordinate_m = 10.0;  ///< |x|, |y|, |z| of a position in the cell frame
/// Drive positions are INTEGER32 (0x607A, 0x6064).
constexpr double kMaxDriveCounts = 2147483647.0;

std::optional<CanBackend> parse_backend(std::string_view name) {
  return core::enum_from_name<CanBackend>(kBackendNames, name);
}

std::array<double, 3> read_vec3(const YamlReader& r, const YAML::Node& n, const std::string& key,
                                double bound, std::string_view unit) {
  if (!n.IsSequence() || n.size() != 3) {
    r.fail(key, n, fmt::format("expected a list of 3 numbers [{}], got {}", unit, YamlReader::describe(n)));
  }
  std::array<double, 3> out{};
  for (std::size_t i = 0; i < 3; ++i) {
    out[i] = r.number_in(n[i], fmt::format("{}[{}]", key, i), -bound, bound, unit);
  }
  return out;
}

/// {position_m: [x, y, z], rpy_rad: [roll, pitch, yaw]}: translation, then
/// rotation about the fixed x, y and z axes in that order (R = Rz Ry Rx).
Eigen::Isometry3d read_pose(const YamlReader& r, const YAML::Node& n, const std::string& key) {
  std::array<double, 3> p{0.0, 0.0, 0.0};
  std::array<double, 3> rpy{0.0, 0.0, 0.0};
  const auto e = r.entries(n, key, {"position_m", "rpy_rad"});
  if (auto it = e.find("position_m"); it != e.end())
    p = read_vec3(r, it->second, key + ".position_m", kMaxCoordinate_m, "m");
  if (auto it = e.find("rpy_rad"); it != e.end())
    rpy = read_vec3(r, it->second, key + ".rpy_rad", kTwoPi, "rad");
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  pose.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  return pose;
}

std::uint8_t read_node_id(const YamlReader& r, const YAML::Node& n, const std::string& key) {
  return static_cast<std::uint8_t>(r.integer_in(n, key, 1, 127));
}

void read_can(const YamlReader& r, const YAML::Node& n, CanSettings& can) {
  const auto e = r.entries(n, "can",
                           {"backend", "interface", "sync_period_s", "heartbeat_period_s",
                            "heartbeat_timeout_s", "sdo_timeout_s", "boot_timeout_s"});
  if (auto it = e.find("backend"); it != e.end())
    can.backend = r.choice(it->second, "can.backend", kBackendNames, parse_backend);
  if (auto it = e.find("interface"); it != e.end()) {
    can.interface = r.text(it->second, "can.interface", "a CAN interface name (can0)");
    const bool plain = std::all_of(can.interface.begin(), can.interface.end(), [](char c) {
      return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
             c == '-' || c == '.';
    });
    if (!plain || can.interface.size() >= IFNAMSIZ) {
      r.fail("can.interface", it->second,
             fmt::format("expected an interface name of 1 to {} letters, digits, '_', '-' or '.', got {}",
                         IFNAMSIZ - 1, core::quote_token(can.interface)));
    }
  } else if (can.backend == CanBackend::kSocketCan) {
    r.fail("can.interface", n, "expected the SocketCAN interface (can0) for backend socketcan, got nothing");
  }
  if (auto it = e.find("sync_period_s"); it != e.end())
    can.sync_period_s = r.number_in(it->second, "can.sync_period_s", 1e-4, 0.1, "s");
  if (auto it = e.find("heartbeat_period_s"); it != e.end()) {
    can.heartbeat_period_s = r.number_in(it->second, "can.heartbeat_period_s", 0.001, 65.535, "s");
    // 0x1017 holds whole milliseconds.
    const double ms = can.heartbeat_period_s * 1e3;
    if (std::abs(ms - std::round(ms)) > 1e-9 * ms) {
      r.fail("can.heartbeat_period_s", it->second,
             fmt::format("expected whole milliseconds (the drives' 0x1017 is in ms), got {:g} s",
                         can.heartbeat_period_s));
    }
  }
  if (auto it = e.find("heartbeat_timeout_s"); it != e.end())
    can.heartbeat_timeout_s = r.number_in(it->second, "can.heartbeat_timeout_s", 0.002, 100.0, "s");
  if (can.heartbeat_timeout_s <= 1.5 * can.heartbeat_period_s) {
    r.fail(
        "can.heartbeat_timeout_s", e.contains("heartbeat_timeout_s") ? e.at("heartbeat_timeout_s") : n,
        fmt::format("expected more than 1.5 heartbeat periods (can.heartbeat_period_s = {:g} s), got {:g} s: "
                    "one late heartbeat would be a lost drive",
                    can.heartbeat_period_s, can.heartbeat_timeout_s));
  }
  if (auto it = e.find("sdo_timeout_s"); it != e.end())
    can.sdo_timeout_s = r.number_in(it->second, "can.sdo_timeout_s", 0.001, 10.0, "s");
  if (auto it = e.find("boot_timeout_s"); it != e.end())
    can.boot_timeout_s = r.number_in(it->second, "can.boot_timeout_s", 0.01, 600.0, "s");
}

void read_joint(const YamlReader& r, const YAML::Node& n, const std::string& key, JointDrive& drive,
                kinematics::JointParameters& link) {
  const auto e = r.entries(n, key, {"node", "dh", "limits", "counts_per_rad", "following_error_window_rad"});
  if (!e.contains("node"))
    r.fail(key + ".node", n, "expected the drive's CANopen node id (1..127), got nothing");
  drive.node_id = read_node_id(r, e.at("node"), key + ".node");
  if (auto it = e.find("dh"); it != e.end()) {
    const std::string k = key + ".dh";
    const auto d = r.entries(it->second, k, {"a_m", "alpha_rad", "d_m", "theta_offset_rad"});
    if (auto f = d.find("a_m"); f != d.end())
      link.dh.a_m = r.number_in(f->second, k + ".a_m", -5.0, 5.0, "m");
    if (auto f = d.find("alpha_rad"); f != d.end())
      link.dh.alpha_rad = r.number_in(f->second, k + ".alpha_rad", -kTwoPi, kTwoPi, "rad");
    if (auto f = d.find("d_m"); f != d.end())
      link.dh.d_m = r.number_in(f->second, k + ".d_m", -5.0, 5.0, "m");
    if (auto f = d.find("theta_offset_rad"); f != d.end())
      link.dh.theta_offset_rad = r.number_in(f->second, k + ".theta_offset_rad", -kTwoPi, kTwoPi, "rad");
  } else {
    r.fail(key + ".dh", n,
           "expected the link's Denavit-Hartenberg parameters {a_m, alpha_rad, d_m}, got nothing");
  }
  if (!e.contains("limits")) {
    r.fail(
        key + ".limits", n,
        "expected the joint's limits {lower_rad, upper_rad, speed_rad_s, acceleration_rad_s2}, got nothing");
  }
  {
    const YAML::Node& limits = e.at("limits");
    const std::string k = key + ".limits";
    const auto l = r.entries(limits, k, {"lower_rad", "upper_rad", "speed_rad_s", "acceleration_rad_s2"});
    const auto need = [&](const char* name, double lo, double hi, std::string_view unit) {
      if (!l.contains(name))
        r.fail(k + "." + name, limits, fmt::format("expected a number [{}], got nothing", unit));
      return r.number_in(l.at(name), k + "." + name, lo, hi, unit);
    };
    link.lower_rad = need("lower_rad", -kTwoPi, kTwoPi, "rad");
    link.upper_rad = need("upper_rad", -kTwoPi, kTwoPi, "rad");
    if (link.lower_rad >= link.upper_rad) {
      r.fail(k + ".upper_rad", l.at("upper_rad"),
             fmt::format("expected more than lower_rad ({:g} rad), got {:g} rad", link.lower_rad,
                         link.upper_rad));
    }
    link.max_speed_rad_s = need("speed_rad_s", 1e-3, 20.0, "rad/s");
    link.max_acceleration_rad_s2 = need("acceleration_rad_s2", 1e-3, 1000.0, "rad/s^2");
  }
  if (auto it = e.find("counts_per_rad"); it != e.end())
    drive.counts_per_rad = r.number_in(it->second, key + ".counts_per_rad", 1.0, 1e8, "counts/rad");
  const double reach = std::max(std::abs(link.lower_rad), std::abs(link.upper_rad)) * drive.counts_per_rad;
  if (reach > kMaxDriveCounts) {
    r.fail(
        key + ".counts_per_rad", e.contains("counts_per_rad") ? e.at("counts_per_rad") : n,
        fmt::format("expected at most {:g} counts/rad: the joint limits would need {:.0f} counts, more than "
                    "the drive's 32-bit position holds",
                    kMaxDriveCounts / std::max(std::abs(link.lower_rad), std::abs(link.upper_rad)), reach));
  }
  if (auto it = e.find("following_error_window_rad"); it != e.end())
    drive.following_error_window_rad =
        r.number_in(it->second, key + ".following_error_window_rad", 1e-5, 1.0, "rad");
}

void read_gripper(const YamlReader& r, const YAML::Node& n, GripperSettings& g) {
  const auto e = r.entries(n, "gripper",
                           {"node", "counts_per_m", "open_m", "closed_m", "speed_m_s", "acceleration_m_s2",
                            "grasp_detection_m", "blocked_following_error_m", "jam_timeout_s"});
  if (auto it = e.find("node"); it != e.end()) g.node_id = read_node_id(r, it->second, "gripper.node");
  if (auto it = e.find("counts_per_m"); it != e.end())
    g.counts_per_m = r.number_in(it->second, "gripper.counts_per_m", 1.0, 1e10, "counts/m");
  if (auto it = e.find("open_m"); it != e.end())
    g.open_m = r.number_in(it->second, "gripper.open_m", 0.0, 0.5, "m");
  if (auto it = e.find("closed_m"); it != e.end())
    g.closed_m = r.number_in(it->second, "gripper.closed_m", 0.0, 0.5, "m");
  if (g.open_m <= g.closed_m) {
    r.fail("gripper.open_m", e.contains("open_m") ? e.at("open_m") : n,
           fmt::format("expected more than gripper.closed_m ({:g} m), got {:g} m", g.closed_m, g.open_m));
  }
  if (auto it = e.find("speed_m_s"); it != e.end())
    g.speed_m_s = r.number_in(it->second, "gripper.speed_m_s", 1e-4, 1.0, "m/s");
  if (auto it = e.find("acceleration_m_s2"); it != e.end())
    g.acceleration_m_s2 = r.number_in(it->second, "gripper.acceleration_m_s2", 1e-4, 100.0, "m/s^2");
  if (auto it = e.find("grasp_detection_m"); it != e.end())
    g.grasp_detection_m = r.number_in(it->second, "gripper.grasp_detection_m", 1e-5, 0.1, "m");
  if (auto it = e.find("blocked_following_error_m"); it != e.end())
    g.blocked_following_error_m =
        r.number_in(it->second, "gripper.blocked_following_error_m", 1e-5, 0.1, "m");
  if (auto it = e.find("jam_timeout_s"); it != e.end())
    g.jam_timeout_s = r.number_in(it->second, "gripper.jam_timeout_s", 0.01, 60.0, "s");
  if (g.open_m * g.counts_per_m > kMaxDriveCounts) {
    r.fail("gripper.counts_per_m", e.contains("counts_per_m") ? e.at("counts_per_m") : n,
           fmt::format("expected at most {:g} counts/m for an opening of {:g} m (32-bit drive position)",
                       kMaxDriveCounts / g.open_m, g.open_m));
  }
}

void read_realtime(const YamlReader& r, const YAML::Node& n, rt::RealtimeSettings& s) {
  const auto e = r.entries(n, "realtime", {"policy", "priority", "cpu", "mlockall"});
  if (auto it = e.find("policy"); it != e.end())
    s.policy = r.choice(it->second, "realtime.policy", rt::kRealtimePolicyNames, rt::parse_realtime_policy);
  if (auto it = e.find("priority"); it != e.end())
    s.priority = static_cast<int>(r.integer_in(it->second, "realtime.priority", 1, 98));
  if (auto it = e.find("cpu"); it != e.end())
    s.cpu = static_cast<int>(r.integer_in(it->second, "realtime.cpu", -1, 1023));
  if (auto it = e.find("mlockall"); it != e.end()) s.mlockall = r.boolean(it->second, "realtime.mlockall");
}

void read_channels(const YamlReader& r, const YAML::Node& n, ChannelSettings& c) {
  const auto e = r.entries(n, "channels", {"cell", "arm_state", "gripper_command"});
  if (auto it = e.find("cell"); it != e.end())
    c.cell = r.text(it->second, "channels.cell", "the cell's name");
  if (auto it = e.find("arm_state"); it != e.end())
    c.arm_state = r.text(it->second, "channels.arm_state", "a channel name");
  if (auto it = e.find("gripper_command"); it != e.end())
    c.gripper_command = r.text(it->second, "channels.gripper_command", "a channel name");
  if (c.arm_state == c.gripper_command) {
    r.fail(
        "channels.gripper_command", e.contains("gripper_command") ? e.at("gripper_command") : n,
        fmt::format("expected a name other than channels.arm_state, got {}", core::quote_token(c.arm_state)));
  }
}

void read_virtual(const YamlReader& r, const YAML::Node& n, const ArmConfig& c, MockArmSettings& v) {
  const auto e = r.entries(n, "mock", {"lag_s", "initial_joints_rad", "object_width_m"});
  if (auto it = e.find("lag_s"); it != e.end())
    v.lag_s = r.number_in(it->second, "mock.lag_s", 0.0, 1.0, "s");
  if (auto it = e.find("initial_joints_rad"); it != e.end()) {
    if (!it->second.IsSequence() || it->second.size() != kJointCount) {
      r.fail("mock.initial_joints_rad", it->second,
             fmt::format("expected a list of {} joint positions [rad], got {}", kJointCount,
                         YamlReader::describe(it->second)));
    }
    for (std::size_t i = 0; i < kJointCount; ++i) {
      const kinematics::JointParameters& j = c.kinematics.joints[i];
      v.initial_joints_rad[i] =
          r.number_in(it->second[i], fmt::format("mock.initial_joints_rad[{}]", i), j.lower_rad, j.upper_rad,
                      fmt::format("rad (joints[{}].limits)", i));
    }
  }
  if (auto it = e.find("object_width_m"); it != e.end())
    v.object_width_m =
        r.number_in(it->second, "mock.object_width_m", 0.0, c.gripper.open_m, "m (below gripper.open_m)");
}

ArmConfig parse(std::string_view text, const fs::path& path) {
  const YamlReader r(path.string());
  const YAML::Node root = r.parse(text);
  const auto e = r.entries(root, "",
                           {"name", "can", "joints", "gripper", "base", "tool", "workspace",
                            "command_timeout_s", "channels", "realtime", "mock"});
  ArmConfig c;
  c.source_file = path.string();
  c.name = path.stem().string();
  if (auto it = e.find("name"); it != e.end()) c.name = r.text(it->second, "name", "the arm's name");
  if (auto it = e.find("can"); it != e.end()) read_can(r, it->second, c.can);
  if (!e.contains("joints"))
    r.fail("joints", root, fmt::format("expected a list of {} joints, got nothing", kJointCount));
  const YAML::Node joints = e.at("joints");
  if (!joints.IsSequence() || joints.size() != kJointCount) {
    r.fail("joints", joints,
           fmt::format("expected a list of {} joints (the driver drives a 6-axis arm), got {}", kJointCount,
                       YamlReader::describe(joints)));
  }
  for (std::size_t i = 0; i < kJointCount; ++i) {
    read_joint(r, joints[i], fmt::format("joints[{}]", i), c.drives[i], c.kinematics.joints[i]);
  }
  if (auto it = e.find("gripper"); it != e.end()) read_gripper(r, it->second, c.gripper);
  // One node id per drive: two drives answering one SDO id would corrupt both.
  std::set<int> ids;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    if (!ids.insert(c.drives[i].node_id).second) {
      r.fail(fmt::format("joints[{}].node", i), joints[i]["node"],
             fmt::format("expected a node id no other drive has, got {} twice", c.drives[i].node_id));
    }
  }
  if (!ids.insert(c.gripper.node_id).second) {
    r.fail("gripper.node", e.contains("gripper") ? e.at("gripper") : root,
           fmt::format("expected a node id no joint has, got {} (a joint's)", c.gripper.node_id));
  }
  if (auto it = e.find("base"); it != e.end()) c.kinematics.base = read_pose(r, it->second, "base");
  if (auto it = e.find("tool"); it != e.end()) c.kinematics.tool = read_pose(r, it->second, "tool");
  if (auto it = e.find("workspace"); it != e.end()) {
    const auto w = r.entries(it->second, "workspace", {"min_m", "max_m"});
    if (auto f = w.find("min_m"); f != w.end())
      c.workspace_min_m = read_vec3(r, f->second, "workspace.min_m", kMaxCoordinate_m, "m");
    if (auto f = w.find("max_m"); f != w.end())
      c.workspace_max_m = read_vec3(r, f->second, "workspace.max_m", kMaxCoordinate_m, "m");
    for (std::size_t i = 0; i < 3; ++i) {
      if (c.workspace_min_m[i] >= c.workspace_max_m[i]) {
        r.fail(fmt::format("workspace.max_m[{}]", i), it->second,
               fmt::format("expected more than workspace.min_m[{}] ({:g} m), got {:g} m", i,
                           c.workspace_min_m[i], c.workspace_max_m[i]));
      }
    }
  }
  if (auto it = e.find("command_timeout_s"); it != e.end())
    c.command_timeout_s = r.number_in(it->second, "command_timeout_s", 0.001, 10.0, "s");
  if (c.command_timeout_s < 2.0 * c.can.sync_period_s) {
    r.fail("command_timeout_s", e.contains("command_timeout_s") ? e.at("command_timeout_s") : root,
           fmt::format("expected at least two SYNC periods ({:g} s), got {:g} s", 2.0 * c.can.sync_period_s,
                       c.command_timeout_s));
  }
  if (auto it = e.find("channels"); it != e.end()) read_channels(r, it->second, c.channels);
  if (c.channels.cell.empty()) {
    r.fail("channels.cell", e.contains("channels") ? e.at("channels") : root,
           "expected the cell's name (softgraspd's cell `name`: the shm segments are "
           "/softgrasp.<cell>.<channel>), "
           "got nothing");
  }
  // The rule softgraspd applies: cell and channel must make a shm segment name.
  for (const auto& [key, channel] : {std::pair{"channels.arm_state", c.channels.arm_state},
                                     std::pair{"channels.gripper_command", c.channels.gripper_command}}) {
    try {
      ipc::validate_segment_name(ipc::segment_name(c.channels.cell, channel));
    } catch (const core::InputError& error) {
      r.fail(key, e.contains("channels") ? e.at("channels") : root, error.what());
    }
  }
  if (auto it = e.find("realtime"); it != e.end()) read_realtime(r, it->second, c.realtime);
  if (auto it = e.find("mock"); it != e.end()) read_virtual(r, it->second, c, c.mock);
  return c;
}

}  // namespace

ArmConfig load_arm_config(const fs::path& path) {
  return parse(core::read_file(path, "arm config", YamlReader::kMaxBytes), path);
}

ArmConfig parse_arm_config(std::string_view yaml_text, const fs::path& path) {
  return parse(yaml_text, path);
}

}  // namespace softgrasp::arm
