// cell_sim_peer: plays camera and arm on softgraspd's shm channels for the
// end-to-end tests (docs/daemon.md, "End-to-end tests").
//
//   cell_sim_peer --cell NAME --scene S.yaml (--keypoints K.csv | --scene-features)
//                 [--rate 100] [--duration 60] [--stale-after-grasp T] [--fault-after-grasp T]
//
// Arm thread (--rate): pops GripperCommands (absolute targets), moves the
// gripper towards the target at a bounded speed (--max-speed), closes the
// jaws on request: a grasp succeeds on the mesh node nearest the gripper if
// it is within --grasp-radius, else the grasp is reported empty. Publishes
// ArmState every period. Camera thread (≤ 30 Hz): once grasped, prescribes
// the gripper's displacement at the grasp node in a sim::TissueWorld
// (Neo-Hookean, the scene's E: not the controller's corotational model),
// solves, and publishes the world positions of the key points' feature
// nodes (ids = mesh node tags, as softgraspd maps the same CSV), or with
// --scene-features the scene's feature nodes (what softgraspd uses for a
// point-cloud goal).
// Fault injection, relative to the grasp: the observation stops (goes
// stale) after --stale-after-grasp s; the arm sets kEmergencyStop and
// driver state kFault after --fault-after-grasp s.

#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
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

struct Options {
  std::string cell, scene, keypoints;
  std::string key_points_channel = "keypoints", arm_channel = "arm_state",
              command_channel = "gripper_command";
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
};

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error(a + ": value expected");
      return argv[++i];
    };
    if (a == "--cell")
      o.cell = next();
    else if (a == "--scene")
      o.scene = next();
    else if (a == "--keypoints")
      o.keypoints = next();
    else if (a == "--scene-features")
      o.scene_features = true;
    else if (a == "--rate")
      o.rate_hz = std::stod(next());
    else if (a == "--duration")
      o.duration_s = std::stod(next());
    else if (a == "--max-speed")
      o.max_speed_m_s = std::stod(next());
    else if (a == "--grasp-radius")
      o.grasp_radius_m = std::stod(next());
    else if (a == "--stale-after-grasp")
      o.stale_after_grasp_s = std::stod(next());
    else if (a == "--fault-after-grasp")
      o.fault_after_grasp_s = std::stod(next());
    else if (a == "--start") {
      o.start.x() = std::stod(next());
      o.start.y() = std::stod(next());
      o.start.z() = std::stod(next());
    } else {
      throw std::runtime_error("unknown option " + a);
    }
  }
  return !o.cell.empty() && !o.scene.empty() && (o.keypoints.empty() == o.scene_features) && o.rate_hz > 0.0;
}

/// What the arm thread shares with the camera thread.
struct Shared {
  std::mutex mutex;
  std::optional<fem::Index> grasp_node;                          // set once grasped
  Eigen::Vector3d grasp_displacement = Eigen::Vector3d::Zero();  // gripper − gripper at closing [m]
  Clock::time_point grasped_at;
};

void camera_main(const Options& o, const fem::Scene& scene, const std::vector<fem::Index>& feature_nodes,
                 Shared& shared) {
  ipc::WriterOptions wo(ipc::segment_name(o.cell, o.key_points_channel));
  wo.unlink_on_close = true;
  ipc::LatestValueWriter<ipc::KeyPointObservation> out(wo);
  auto obs = std::make_unique<ipc::KeyPointObservation>();
  obs->count = static_cast<std::uint32_t>(feature_nodes.size());
  for (std::size_t i = 0; i < feature_nodes.size(); ++i) {
    obs->key_points[i].id =
        static_cast<std::uint32_t>(scene.mesh.node_tags[static_cast<std::size_t>(feature_nodes[i])]);
    obs->key_points[i].valid = 1;
  }
  std::unique_ptr<sim::TissueWorld> world;
  Eigen::Vector3d applied = Eigen::Vector3d::Zero();
  fem::MaterialParams material = scene.material;
  material.model = fem::MaterialModel::kNeoHookean;
  const auto period = std::chrono::duration<double>(1.0 / o.camera_hz);
  auto next = Clock::now();
  while (!g_stop) {
    std::optional<fem::Index> node;
    Eigen::Vector3d target = Eigen::Vector3d::Zero();
    Clock::time_point grasped_at;
    {
      std::lock_guard lock(shared.mutex);
      node = shared.grasp_node;
      target = shared.grasp_displacement;
      grasped_at = shared.grasped_at;
    }
    if (node && !world) {
      const std::vector<fem::Index> grasp{*node};
      world = std::make_unique<sim::TissueWorld>(scene.mesh, material, scene.fixed_nodes, grasp);
    }
    if (world && (target - applied).norm() > 1e-9) {
      const fem::StaticReport r = world->move_grasps(target - applied);
      if (r.converged()) {
        applied = target;
      } else {
        std::fprintf(stderr, "cell_sim_peer: world solve did not converge\n");
      }
    }
    const bool stale = node && o.stale_after_grasp_s >= 0.0 &&
                       Clock::now() - grasped_at > std::chrono::duration<double>(o.stale_after_grasp_s);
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
    next += std::chrono::duration_cast<Clock::duration>(period);
    std::this_thread::sleep_until(next);
    if (Clock::now() > next + std::chrono::milliseconds(100)) next = Clock::now();
  }
}

int run(const Options& o) {
  const fem::Scene scene = fem::load_scene(o.scene);
  std::vector<fem::Index> feature_nodes;
  if (o.scene_features) {
    feature_nodes = scene.feature_nodes;
  } else {
    const planner::FeatureTarget target = planner::load_key_point_target(scene, o.keypoints);
    for (const planner::FeaturePoint& f : target.features) feature_nodes.push_back(f.node);
  }
  if (feature_nodes.size() > ipc::KeyPointObservation::kMaxKeyPoints) {
    std::fprintf(stderr, "cell_sim_peer: %zu features, an observation carries at most %u\n",
                 feature_nodes.size(), ipc::KeyPointObservation::kMaxKeyPoints);
    return 2;
  }

  ipc::WriterOptions wo(ipc::segment_name(o.cell, o.arm_channel));
  wo.unlink_on_close = true;
  ipc::LatestValueWriter<ipc::ArmState> arm_out(wo);
  ipc::RingReader<ipc::GripperCommand> commands(
      ipc::ReaderOptions(ipc::segment_name(o.cell, o.command_channel)));

  Shared shared;
  std::thread camera([&] { camera_main(o, scene, feature_nodes, shared); });

  ipc::ArmState arm;
  arm.driver_state = ipc::DriverState::kReady;
  arm.grasp_state = ipc::GraspState::kOpen;
  arm.gripper_opening_m = 0.02;
  Eigen::Vector3d position = o.start;
  Eigen::Vector3d target_position = position;
  Eigen::Vector3d at_close = position;
  bool closing = false;
  Clock::time_point closing_since;
  const double dt = 1.0 / o.rate_hz;
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(dt));
  const auto end =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.duration_s));
  auto next = Clock::now();
  std::uint64_t commands_seen = 0;
  while (!g_stop && Clock::now() < end) {
    ipc::GripperCommand c;
    while (commands.pop(c).updated) {
      ++commands_seen;
      arm.last_command_sequence = c.sequence;
      if (arm.driver_state == ipc::DriverState::kFault) continue;
      if (c.mode == ipc::CommandMode::kMove) {
        target_position =
            c.reference == ipc::PoseReference::kAbsolute
                ? Eigen::Vector3d(c.position_m.x, c.position_m.y, c.position_m.z)
                : target_position + Eigen::Vector3d(c.position_m.x, c.position_m.y, c.position_m.z);
        arm.driver_state = ipc::DriverState::kMoving;
      } else {
        target_position = position;
        arm.driver_state =
            c.mode == ipc::CommandMode::kHold ? ipc::DriverState::kHolding : ipc::DriverState::kQuickStopped;
      }
      if (c.gripper == ipc::GripperAction::kClose && !closing &&
          arm.grasp_state != ipc::GraspState::kGrasped) {
        closing = true;
        closing_since = Clock::now();
        arm.grasp_state = ipc::GraspState::kClosing;
      } else if (c.gripper == ipc::GripperAction::kOpen && arm.grasp_state != ipc::GraspState::kOpen &&
                 arm.grasp_state != ipc::GraspState::kClosing) {
        arm.grasp_state = ipc::GraspState::kOpen;
        std::lock_guard lock(shared.mutex);
        shared.grasp_node.reset();
      }
    }
    // Bounded speed towards the target.
    const Eigen::Vector3d step = target_position - position;
    const double max_step = o.max_speed_m_s * dt;
    position += step.norm() > max_step ? Eigen::Vector3d(step * (max_step / step.norm())) : step;
    if (closing && Clock::now() - closing_since > std::chrono::duration<double>(o.close_time_s)) {
      closing = false;
      Eigen::Index nearest = 0;
      (scene.mesh.nodes.colwise() - position).colwise().norm().minCoeff(&nearest);
      if ((scene.mesh.nodes.col(nearest) - position).norm() <= o.grasp_radius_m) {
        arm.grasp_state = ipc::GraspState::kGrasped;
        arm.gripper_opening_m = 0.005;
        at_close = position;
        std::lock_guard lock(shared.mutex);
        shared.grasp_node = static_cast<fem::Index>(nearest);
        shared.grasped_at = Clock::now();
        std::fprintf(stderr, "cell_sim_peer: grasped node %lld\n",
                     static_cast<long long>(scene.mesh.node_tags[static_cast<std::size_t>(nearest)]));
      } else {
        arm.grasp_state = ipc::GraspState::kClosedEmpty;
        arm.gripper_opening_m = 0.0;
        std::fprintf(stderr, "cell_sim_peer: closed empty (nearest node %.4f m away)\n",
                     (scene.mesh.nodes.col(nearest) - position).norm());
      }
    }
    Clock::time_point grasped_at;
    bool grasped = false;
    {
      std::lock_guard lock(shared.mutex);
      if (shared.grasp_node) {
        grasped = true;
        shared.grasp_displacement = position - at_close;
        grasped_at = shared.grasped_at;
      }
    }
    if (grasped && o.fault_after_grasp_s >= 0.0 &&
        Clock::now() - grasped_at > std::chrono::duration<double>(o.fault_after_grasp_s) &&
        arm.driver_state != ipc::DriverState::kFault) {
      arm.fault_bits |= ipc::ArmFault::kEmergencyStop;
      arm.driver_state = ipc::DriverState::kFault;
      std::fprintf(stderr, "cell_sim_peer: arm fault injected\n");
    }
    arm.time_ns = ipc::monotonic_now_ns();
    arm.gripper_position_m = {position.x(), position.y(), position.z()};
    arm_out.write(arm);
    next += period;
    std::this_thread::sleep_until(next);
  }
  g_stop = true;
  camera.join();
  std::fprintf(stderr, "cell_sim_peer: done, %llu commands\n",
               static_cast<unsigned long long>(commands_seen));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  Options o;
  try {
    if (!parse(argc, argv, o)) {
      std::fprintf(stderr,
                   "usage: cell_sim_peer --cell NAME --scene S.yaml (--keypoints K.csv | --scene-features) "
                   "[options]\n");
      return 64;
    }
    return run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cell_sim_peer: %s\n", e.what());
    return 1;
  }
}
