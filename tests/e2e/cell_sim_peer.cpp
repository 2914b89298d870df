// cell_sim_peer: plays the camera, the arm, or both on softgraspd's shm
// channels for the end-to-end tests (docs/daemon.md, "End-to-end tests").
//
//   cell_sim_peer --cell NAME --scene S.yaml [--role both|camera|arm]
//                 (--keypoints K.csv | --scene-features)   camera and both only
//                 [--duration 60] [--grasp-radius 0.003]
//                 [--rate 100] [--max-speed 0.05] [--start X Y Z] [--fault-after-grasp T]   arm side
//                 [--stale-after-grasp T]                                                camera side
//
// Arm side (--rate): pops GripperCommands (absolute or incremental
// targets), moves the gripper towards the target at a bounded speed
// (--max-speed), closes the jaws on request: the grasp succeeds
// (kGrasped) if a mesh node of the scene is within --grasp-radius of the
// gripper when closing ends, else it is reported empty (kClosedEmpty).
// Publishes ArmState every period, the channel the daemon reads. A real
// arm driver (softgrasp-arm) does the same on the same channels.
//
// Camera side (≤ 30 Hz): knows the gripper only from the ArmState channel,
// read as a second reader beside the daemon. When the state becomes
// kGrasped, the grasp node is the mesh node nearest the reported gripper
// position (none if farther than --grasp-radius); while grasped it
// prescribes gripper − gripper-at-the-grasp at that node in a
// sim::TissueWorld (Neo-Hookean, the scene's E: not the controller's
// corotational model), solves, and publishes the world positions of the
// key points' feature nodes (ids = mesh node tags, as softgraspd maps the
// same CSV), or with --scene-features the scene's feature nodes (what
// softgraspd uses for a point-cloud goal). Any other fresh state releases
// the tissue (back to rest). A stale or absent ArmState channel leaves the
// gripper unknown: the camera keeps publishing the last world (a real
// camera keeps seeing the tissue) and logs it once per loss.
//
// --role both (default) runs the two sides as two threads of one process,
// talking through the same ArmState segment as the split roles, so each
// side exists once. --role arm / --role camera run one side each (the
// camera beside a real arm driver, or two peers in the tests).
//
// Fault injection, relative to the grasp as each side sees it: the camera
// stops publishing (the observation goes stale) --stale-after-grasp s after
// it saw the grasp; the arm sets kEmergencyStop and driver state kFault
// --fault-after-grasp s after its own grasp.
//
// Exit codes: 0 done (duration, SIGTERM or SIGINT); 2 a bad command line
// (unknown option, bad number, missing or misplaced option), with a
// message; 1 anything else (e.g. a scene that does not load).

#include <fmt/format.h>

#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "softgrasp/fem/scene.hpp"
#include "softgrasp/ipc/clock.hpp"
#include "softgrasp/ipc/latest_value_channel.hpp"
#include "softgrasp/ipc/payloads.hpp"
#include "softgrasp/ipc/ring_channel.hpp"
#include "softgrasp/ipc/segment_name.hpp"
#include "softgrasp/planner/targets.hpp"
#include "softgrasp/sim/closed_loop.hpp"

namespace {

using namespace softgrasp;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

/// The camera side's limit on the arm's heartbeat [ns]: the development
/// cell's arm_state_timeout_s (0.3 s), so a loaded VM's stall of the arm
/// thread does not make the gripper unknown (which would only hold the
/// world, never release it).
constexpr std::int64_t kArmStaleAfterNs = 300'000'000;

enum class Role { kBoth, kCamera, kArm };

struct Options {
  std::string cell, scene, keypoints;
  std::string key_points_channel = "keypoints", arm_channel = "arm_state",
              command_channel = "gripper_command";
  Role role = Role::kBoth;
  double rate_hz = 100.0;
  double duration_s = 60.0;
  double max_speed_m_s = 0.05;
  double grasp_radius_m = 0.003;
  double close_time_s = 0.2;
  double camera_hz = 30.0;
  double stale_after_grasp_s = -1.0;
  double fault_after_grasp_s = -1.0;
  bool scene_features = false;
  Eigen::Vector3d start{0.0, 0.0, 0.07};

  [[nodiscard]] bool has_arm() const { return role != Role::kCamera; }
  [[nodiscard]] bool has_camera() const { return role != Role::kArm; }
};

/// A bad command line: exit 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The whole of `text` as a finite number, or a UsageError naming `flag`.
double number(const std::string& flag, const std::string& text) {
  double v = 0.0;
  const char* const end = text.data() + text.size();
  const auto [stop, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc{} || stop != end || !std::isfinite(v)) {
    throw UsageError(flag + ": expected a number, got '" + text + "'");
  }
  return v;
}

Options parse(int argc, char** argv) {
  Options o;
  std::vector<std::string> arm_only, camera_only;  // options given that only one side reads
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw UsageError(a + ": value expected");
      return argv[++i];
    };
    if (a == "--cell") {
      o.cell = next();
    } else if (a == "--scene") {
      o.scene = next();
    } else if (a == "--role") {
      const std::string r = next();
      if (r == "both") {
        o.role = Role::kBoth;
      } else if (r == "camera") {
        o.role = Role::kCamera;
      } else if (r == "arm") {
        o.role = Role::kArm;
      } else {
        throw UsageError("--role: expected both, camera or arm, got '" + r + "'");
      }
    } else if (a == "--keypoints") {
      o.keypoints = next();
      camera_only.push_back(a);
    } else if (a == "--scene-features") {
      o.scene_features = true;
      camera_only.push_back(a);
    } else if (a == "--stale-after-grasp") {
      o.stale_after_grasp_s = number(a, next());
      camera_only.push_back(a);
    } else if (a == "--duration") {
      o.duration_s = number(a, next());
    } else if (a == "--grasp-radius") {
      o.grasp_radius_m = number(a, next());
    } else if (a == "--rate") {
      o.rate_hz = number(a, next());
      arm_only.push_back(a);
    } else if (a == "--max-speed") {
      o.max_speed_m_s = number(a, next());
      arm_only.push_back(a);
    } else if (a == "--fault-after-grasp") {
      o.fault_after_grasp_s = number(a, next());
      arm_only.push_back(a);
    } else if (a == "--start") {
      o.start.x() = number(a, next());
      o.start.y() = number(a, next());
      o.start.z() = number(a, next());
      arm_only.push_back(a);
    } else {
      throw UsageError("unknown option '" + a + "'");
    }
  }
  if (o.cell.empty()) throw UsageError("--cell is required");
  if (o.scene.empty()) throw UsageError("--scene is required");
  if (!o.has_arm() && !arm_only.empty()) throw UsageError(arm_only.front() + ": the camera role has no arm");
  if (!o.has_camera() && !camera_only.empty()) {
    throw UsageError(camera_only.front() + ": the arm role has no camera");
  }
  if (o.has_camera() && o.keypoints.empty() == !o.scene_features) {
    throw UsageError("exactly one of --keypoints K.csv and --scene-features is required");
  }
  const auto positive = [](const char* flag, double v) {
    if (!(v > 0.0)) throw UsageError(fmt::format("{}: expected > 0, got {}", flag, v));
  };
  positive("--rate", o.rate_hz);
  positive("--duration", o.duration_s);
  positive("--max-speed", o.max_speed_m_s);
  positive("--grasp-radius", o.grasp_radius_m);
  return o;
}

/// The mesh node nearest `p` if it is within `radius` [m]; `distance` is
/// set to the nearest node's distance [m] either way. The one grasp test of
/// both sides: the arm decides kGrasped with it, the camera the grasp node.
std::optional<fem::Index> node_within(const fem::Scene& scene, const Eigen::Vector3d& p, double radius,
                                      double& distance) {
  Eigen::Index nearest = 0;
  distance = (scene.mesh.nodes.colwise() - p).colwise().norm().minCoeff(&nearest);
  if (distance > radius) return std::nullopt;
  return static_cast<fem::Index>(nearest);
}

long long tag(const fem::Scene& scene, fem::Index node) {
  return static_cast<long long>(scene.mesh.node_tags[static_cast<std::size_t>(node)]);
}

Eigen::Vector3d to_eigen(const ipc::Vec3& v) { return {v.x, v.y, v.z}; }

// ------------------------------------------------------------------ arm side

/// Commands in (the daemon's ring), ArmState out. The channels are opened
/// by the constructor, so in `both` the ArmState segment exists before the
/// camera thread starts reading it.
class ArmSide {
 public:
  ArmSide(const Options& o, const fem::Scene& scene)
      : o_(o),
        scene_(scene),
        out_(writer_options(o)),
        commands_(ipc::ReaderOptions(segment(o.command_channel))) {
    arm_.driver_state = ipc::DriverState::kReady;
    arm_.grasp_state = ipc::GraspState::kOpen;
    arm_.gripper_opening_m = 0.02;
    position_ = target_ = o.start;
  }
  ArmSide(const ArmSide&) = delete;
  ArmSide& operator=(const ArmSide&) = delete;

  /// Runs until `end` or a signal.
  void run(Clock::time_point end) {
    const double dt = 1.0 / o_.rate_hz;
    const auto period = seconds(dt);
    auto next = Clock::now();
    while (!g_stop && Clock::now() < end) {
      ipc::GripperCommand c;
      while (commands_.pop(c).updated) apply_(c);
      // Bounded speed towards the target.
      const Eigen::Vector3d step = target_ - position_;
      const double max_step = o_.max_speed_m_s * dt;
      position_ += step.norm() > max_step ? Eigen::Vector3d(step * (max_step / step.norm())) : step;
      if (closing_since_ && Clock::now() - *closing_since_ > seconds(o_.close_time_s)) finish_closing_();
      if (grasped_at_ && o_.fault_after_grasp_s >= 0.0 &&
          Clock::now() - *grasped_at_ > seconds(o_.fault_after_grasp_s) &&
          arm_.driver_state != ipc::DriverState::kFault) {
        arm_.fault_bits |= ipc::ArmFault::kEmergencyStop;
        arm_.driver_state = ipc::DriverState::kFault;
        std::fprintf(stderr, "cell_sim_peer: arm fault injected\n");
      }
      arm_.time_ns = ipc::monotonic_now_ns();
      arm_.gripper_position_m = {position_.x(), position_.y(), position_.z()};
      out_.write(arm_);
      next += period;
      std::this_thread::sleep_until(next);
    }
    std::fprintf(stderr, "cell_sim_peer: arm done, %llu commands\n",
                 static_cast<unsigned long long>(commands_seen_));
  }

 private:
  std::string segment(const std::string& channel) const { return ipc::segment_name(o_.cell, channel); }
  static ipc::WriterOptions writer_options(const Options& o) {
    ipc::WriterOptions wo(ipc::segment_name(o.cell, o.arm_channel));
    wo.unlink_on_close = true;
    return wo;
  }

  void apply_(const ipc::GripperCommand& c) {
    ++commands_seen_;
    arm_.last_command_sequence = c.sequence;
    if (arm_.driver_state == ipc::DriverState::kFault) return;
    if (c.mode == ipc::CommandMode::kMove) {
      const Eigen::Vector3d p = to_eigen(c.position_m);
      target_ = c.reference == ipc::PoseReference::kAbsolute ? p : Eigen::Vector3d(target_ + p);
      arm_.driver_state = ipc::DriverState::kMoving;
    } else {
      target_ = position_;
      arm_.driver_state =
          c.mode == ipc::CommandMode::kHold ? ipc::DriverState::kHolding : ipc::DriverState::kQuickStopped;
    }
    if (c.gripper == ipc::GripperAction::kClose && !closing_since_ &&
        arm_.grasp_state != ipc::GraspState::kGrasped) {
      closing_since_ = Clock::now();
      arm_.grasp_state = ipc::GraspState::kClosing;
    } else if (c.gripper == ipc::GripperAction::kOpen && arm_.grasp_state != ipc::GraspState::kOpen &&
               arm_.grasp_state != ipc::GraspState::kClosing) {
      arm_.grasp_state = ipc::GraspState::kOpen;
      grasped_at_.reset();
    }
  }

  void finish_closing_() {
    closing_since_.reset();
    double distance = 0.0;
    if (const auto node = node_within(scene_, position_, o_.grasp_radius_m, distance)) {
      arm_.grasp_state = ipc::GraspState::kGrasped;
      arm_.gripper_opening_m = 0.005;
      grasped_at_ = Clock::now();
      std::fprintf(stderr, "cell_sim_peer: arm grasped node %lld\n", tag(scene_, *node));
    } else {
      arm_.grasp_state = ipc::GraspState::kClosedEmpty;
      arm_.gripper_opening_m = 0.0;
      std::fprintf(stderr, "cell_sim_peer: arm closed empty (nearest node %.4f m away)\n", distance);
    }
  }

  const Options& o_;
  const fem::Scene& scene_;
  ipc::LatestValueWriter<ipc::ArmState> out_;
  ipc::RingReader<ipc::GripperCommand> commands_;
  ipc::ArmState arm_;
  Eigen::Vector3d position_, target_;
  std::optional<Clock::time_point> closing_since_;
  std::optional<Clock::time_point> grasped_at_;
  std::uint64_t commands_seen_ = 0;
};

// --------------------------------------------------------------- camera side

/// What the camera knows of the gripper, from the ArmState channel alone.
class GripperView {
 public:
  GripperView(const Options& o, const fem::Scene& scene) : o_(o), scene_(scene), in_(reader_options(o)) {}

  /// Polls the channel (never blocks) and updates the grasp.
  void poll() {
    const ipc::ReadInfo info = in_.read();
    // kBusy: alive and mid-write, the previous value stands (as the daemon
    // takes it).
    const bool known = info.status == ipc::Status::kFresh || info.status == ipc::Status::kBusy;
    if (!known) {
      if (known_) {
        std::fprintf(stderr, "cell_sim_peer: camera: arm state %s: gripper unknown, keeping the last world\n",
                     std::string(ipc::to_string(info.status)).c_str());
      }
      known_ = false;
      return;
    }
    if (!known_ && known_once_) std::fprintf(stderr, "cell_sim_peer: camera: arm state fresh again\n");
    known_ = true;
    known_once_ = true;
    const ipc::ArmState& arm = in_.value();
    const Eigen::Vector3d gripper = to_eigen(arm.gripper_position_m);
    if (arm.grasp_state != ipc::GraspState::kGrasped) {
      if (node_) std::fprintf(stderr, "cell_sim_peer: camera: released node %lld\n", tag(scene_, *node_));
      node_.reset();
      in_grasp_ = false;
      return;
    }
    if (!in_grasp_) {
      // The first kGrasped sample: the gripper is where the arm closed.
      in_grasp_ = true;
      double distance = 0.0;
      node_ = node_within(scene_, gripper, o_.grasp_radius_m, distance);
      at_grasp_ = gripper;
      grasped_at_ = Clock::now();
      if (node_) {
        std::fprintf(stderr, "cell_sim_peer: camera: grasp seen at node %lld\n", tag(scene_, *node_));
      } else {
        std::fprintf(stderr,
                     "cell_sim_peer: camera: grasped, but no node within %.4f m (%.4f m): nothing held\n",
                     o_.grasp_radius_m, distance);
      }
    }
    displacement_ = gripper - at_grasp_;
  }

  /// The held node, if any (kept while the gripper is unknown).
  [[nodiscard]] const std::optional<fem::Index>& node() const { return node_; }
  /// Gripper − gripper at the grasp [m]; the last known while unknown.
  [[nodiscard]] const Eigen::Vector3d& displacement() const { return displacement_; }
  /// When this side saw the grasp (meaningful while node()).
  [[nodiscard]] Clock::time_point grasped_at() const { return grasped_at_; }

 private:
  // A second latest-value reader of the segment the daemon reads: a reader
  // attaches with ConsumerAttachment::Role::kReader, i.e. O_RDONLY and
  // PROT_READ, takes no lock (only a ring consumer takes one), and its
  // seqlock read only loads, so the daemon's reader never sees this one.
  static ipc::ReaderOptions reader_options(const Options& o) {
    ipc::ReaderOptions ro(ipc::segment_name(o.cell, o.arm_channel));
    ro.stale_after_ns = kArmStaleAfterNs;
    return ro;
  }

  const Options& o_;
  const fem::Scene& scene_;
  ipc::LatestValueReader<ipc::ArmState> in_;
  bool known_ = false;
  bool known_once_ = false;  // a fresh state after a loss is "again"
  bool in_grasp_ = false;    // a kGrasped episode, held node or not
  std::optional<fem::Index> node_;
  Eigen::Vector3d at_grasp_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d displacement_ = Eigen::Vector3d::Zero();
  Clock::time_point grasped_at_;
};

void camera_main(const Options& o, const fem::Scene& scene, const std::vector<fem::Index>& feature_nodes,
                 Clock::time_point end) {
  ipc::WriterOptions wo(ipc::segment_name(o.cell, o.key_points_channel));
  wo.unlink_on_close = true;
  ipc::LatestValueWriter<ipc::KeyPointObservation> out(wo);
  GripperView gripper(o, scene);
  auto obs = std::make_unique<ipc::KeyPointObservation>();
  obs->count = static_cast<std::uint32_t>(feature_nodes.size());
  for (std::size_t i = 0; i < feature_nodes.size(); ++i) {
    obs->key_points[i].id = static_cast<std::uint32_t>(tag(scene, feature_nodes[i]));
    obs->key_points[i].valid = 1;
  }
  std::unique_ptr<sim::TissueWorld> world;
  Eigen::Vector3d applied = Eigen::Vector3d::Zero();
  fem::MaterialParams material = scene.material;
  material.model = fem::MaterialModel::kNeoHookean;
  const auto period = seconds(1.0 / o.camera_hz);
  auto next = Clock::now();
  while (!g_stop && Clock::now() < end) {
    // Between frames the arm state is polled every millisecond, so the
    // grasp is taken from the first kGrasped sample (the arm writes at
    // --rate, faster than frames come).
    for (;;) {
      gripper.poll();
      const auto now = Clock::now();
      if (now >= next || g_stop) break;
      std::this_thread::sleep_until(std::min(next, now + std::chrono::milliseconds(1)));
    }
    if (!gripper.node()) {
      world.reset();  // released (or never held): the tissue at rest
      applied.setZero();
    } else if (!world) {
      const std::vector<fem::Index> grasp{*gripper.node()};
      world = std::make_unique<sim::TissueWorld>(scene.mesh, material, scene.fixed_nodes, grasp);
    }
    const Eigen::Vector3d target = gripper.displacement();
    if (world && (target - applied).norm() > 1e-9) {
      const fem::StaticReport r = world->move_grasps(target - applied);
      if (r.converged()) {
        applied = target;
      } else {
        std::fprintf(stderr, "cell_sim_peer: world solve did not converge\n");
      }
    }
    const bool stale = gripper.node() && o.stale_after_grasp_s >= 0.0 &&
                       Clock::now() - gripper.grasped_at() > seconds(o.stale_after_grasp_s);
    if (!stale) {
      const Eigen::Matrix3Xd& x = world ? world->positions() : scene.mesh.nodes;
      obs->capture_time_ns = ipc::monotonic_now_ns();
      obs->frame_id += 1;
      for (std::size_t i = 0; i < feature_nodes.size(); ++i) {
        const auto c = x.col(feature_nodes[i]);
        obs->key_points[i].position_m = {c.x(), c.y(), c.z()};
      }
      out.write(*obs);
    }
    next += period;
    if (Clock::now() > next + std::chrono::milliseconds(100)) next = Clock::now();
  }
}

/// The features the camera reports: the key-point CSV's, or the scene's.
std::vector<fem::Index> observed_nodes(const Options& o, const fem::Scene& scene) {
  std::vector<fem::Index> nodes;
  if (o.scene_features) {
    nodes = scene.feature_nodes;
  } else {
    const planner::FeatureTarget target = planner::load_key_point_target(scene, o.keypoints);
    for (const planner::FeaturePoint& f : target.features) nodes.push_back(f.node);
  }
  if (nodes.size() > ipc::KeyPointObservation::kMaxKeyPoints) {
    throw std::runtime_error(fmt::format("{} features, an observation carries at most {}", nodes.size(),
                                         ipc::KeyPointObservation::kMaxKeyPoints));
  }
  return nodes;
}

int run(const Options& o) {
  const fem::Scene scene = fem::load_scene(o.scene);
  const std::vector<fem::Index> feature_nodes =
      o.has_camera() ? observed_nodes(o, scene) : std::vector<fem::Index>{};
  const auto end = Clock::now() + seconds(o.duration_s);
  switch (o.role) {
    case Role::kArm:
      ArmSide(o, scene).run(end);
      break;
    case Role::kCamera:
      camera_main(o, scene, feature_nodes, end);
      break;
    case Role::kBoth: {
      ArmSide arm(o, scene);
      std::thread camera([&] { camera_main(o, scene, feature_nodes, end); });
      arm.run(end);
      g_stop = true;
      camera.join();
      break;
    }
  }
  std::fprintf(stderr, "cell_sim_peer: done\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  try {
    const Options o = parse(argc, argv);
    return run(o);
  } catch (const UsageError& e) {
    std::fprintf(stderr,
                 "cell_sim_peer: %s\n"
                 "usage: cell_sim_peer --cell NAME --scene S.yaml [--role both|camera|arm] "
                 "(--keypoints K.csv | --scene-features) [options]\n",
                 e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cell_sim_peer: %s\n", e.what());
    return 1;
  }
}
