#include "planning_worker.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <exception>
#include <string_view>

#include "softgrasp/cloud/key_points.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/core/spelling.hpp"
#include "softgrasp/core/text.hpp"
#include "softgrasp/dds/conversions.hpp"
#include "softgrasp/loop/bounded_text.hpp"
#include "softgrasp/planner/grasp_selection.hpp"
#include "softgrasp/planner/method_choice.hpp"
#include "softgrasp/rt/clock.hpp"
#include "softgrasp/rt/realtime.hpp"

namespace softgrasp::daemon {
namespace {

using namespace std::chrono_literals;

void set_text(messages::BoundedText& out, std::string_view text) noexcept {
  std::size_t n = std::min<std::size_t>(text.size(), out.chars.size() - 1);
  // A cut text ends on a whole UTF-8 character (the planner's messages have × and →).
  if (n < text.size()) {
    while (n > 0 && (static_cast<unsigned char>(text[n]) & 0xC0U) == 0x80U) --n;
  }
  std::memcpy(out.chars.data(), text.data(), n);
  out.chars[n] = '\0';
}

std::int64_t now_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

ipc::Vec3 to_vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

std::string text_of(const messages::BoundedText& t) {
  return std::string(t.chars.data(), strnlen(t.chars.data(), t.chars.size()));
}

}  // namespace

std::unique_ptr<CycleBundle> make_bundle(const fem::Scene& scene, const loop::CycleSetup& setup,
                                         const loop::CycleConfig& config,
                                         const rt::RealtimeSettings& realtime, std::uint64_t serial) {
  auto bundle = std::make_unique<CycleBundle>();
  bundle->serial = serial;
  bundle->cycle = std::make_unique<loop::ControlCycle>(scene, setup, config);
  if (config.compliance == loop::ComplianceMode::kAsynchronous) {
    loop::UpdaterOptions options;
    const int priority = realtime.factorization_priority;
    const rt::RealtimePolicy policy = realtime.policy;
    options.on_thread_start = [priority, policy] {
      try {
        if (priority > 0) (void)rt::apply_worker_priority(priority, rt::RealtimePolicy::kBestEffort);
      } catch (...) {
        // best effort on this thread (noexcept): the loop's own setup enforces
      }
      (void)policy;
    };
    bundle->updater =
        std::make_unique<loop::ComplianceUpdater>(bundle->cycle->compliance_link(), std::move(options));
    bundle->updater->start();
  }
  return bundle;
}

PlanningWorker::PlanningWorker(const config::CellConfig& config, const fem::Scene& scene,
                               const loop::CycleConfig& cycle_config, CycleExchange& exchange,
                               dds::BridgeChannels& channels)
    : config_(config),
      scene_(scene),
      cycle_config_(cycle_config),
      mesh_origin_(cycle_config.mesh_to_cell_m.x, cycle_config.mesh_to_cell_m.y,
                   cycle_config.mesh_to_cell_m.z),
      exchange_(exchange),
      channels_(channels),
      num_arms_(static_cast<int>(config.channels.arm_state.size())) {}

PlanningWorker::~PlanningWorker() { stop(); }

loop::CycleSetup PlanningWorker::initial_setup(const fem::Scene& scene, int arms) {
  if (static_cast<int>(scene.candidate_nodes.size()) < arms) {
    throw core::InputError(fmt::format("scene '{}': {} candidate nodes, the cell has {} arms", scene.name,
                                       scene.candidate_nodes.size(), arms));
  }
  loop::CycleSetup setup;
  setup.grasp_nodes = {scene.candidate_nodes.begin(), scene.candidate_nodes.begin() + arms};
  return setup;
}

std::unique_ptr<CycleBundle> PlanningWorker::initial_bundle() {
  return make_bundle(scene_, initial_setup(scene_, num_arms_), cycle_config_, config_.realtime,
                     next_serial_++);
}

void PlanningWorker::start() {
  thread_ = std::thread([this] { run_(); });
}

void PlanningWorker::stop() noexcept {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void PlanningWorker::run_() noexcept {
  while (!stop_.load()) {
    try {
      poll_once_();
    } catch (const std::exception& e) {
      spdlog::error("planning thread: {}", e.what());
    }
    std::this_thread::sleep_for(2ms);
  }
  delete exchange_.retired.exchange(nullptr);
}

void PlanningWorker::poll_once_() {
  delete exchange_.retired.exchange(nullptr);
  if (CycleBundle* refused = exchange_.refused.exchange(nullptr, std::memory_order_acq_rel)) {
    const messages::Mode mode = refused->refused_in;
    drop_(std::unique_ptr<CycleBundle>(refused),
          fmt::format("the cell is in mode {} now (taken only in idle or planned)", loop::to_string(mode)));
  }
  const std::uint64_t requests = exchange_.plan_requests.load(std::memory_order_acquire);
  if (requests != plan_requests_seen_) {
    plan_requests_seen_ = requests;
    on_plan_request_(exchange_.plan_request_id.load(std::memory_order_relaxed),
                     exchange_.plan_request_goal.load(std::memory_order_relaxed));
  }
  // One goal per pass, so a plan request never waits behind a queue of them.
  auto goal = std::make_unique<messages::Goal>();
  if (channels_.goals.try_pop(*goal)) on_goal_(*goal);
}

void PlanningWorker::drop_(std::unique_ptr<CycleBundle> bundle, const std::string& why) {
  switch (bundle->origin) {
    case CycleBundle::Origin::kGoal:
      spdlog::warn("goal {} not taken: {}", bundle->request_id, why);
      reply_(bundle->request_id, false, fmt::format("goal rejected: {}", why));
      break;
    case CycleBundle::Origin::kPlan:
      spdlog::warn("plan {} not taken: {}", bundle->request_id, why);
      reply_(bundle->request_id, false, fmt::format("plan dropped: {}", why));
      break;
    case CycleBundle::Origin::kInitial:
      break;
  }
}

void PlanningWorker::reply_(std::uint64_t request_id, bool accepted, const std::string& text) noexcept {
  messages::CommandReply reply;
  reply.request_id = request_id;
  reply.accepted = accepted;
  set_text(reply.reason, text);
  if (!exchange_.replies.try_push(reply)) spdlog::warn("planning reply {} dropped (queue full)", request_id);
}

void PlanningWorker::hand_over_(std::unique_ptr<CycleBundle> bundle) {
  const std::string by =
      fmt::format("superseded by {} {} before it was in force",
                  bundle->origin == CycleBundle::Origin::kGoal ? "goal" : "plan", bundle->request_id);
  // The loop takes or refuses a pending bundle at its next tick: one still
  // there is replaced, and answered.
  std::unique_ptr<CycleBundle> old(exchange_.pending.exchange(bundle.release(), std::memory_order_acq_rel));
  if (old) drop_(std::move(old), by);
}

std::string PlanningWorker::cloud_target_(const messages::Goal& goal, planner::FeatureTarget& target) const {
  const std::uint64_t id = goal.request_id;
  const planner::CloudTargetOptions options;  // no transform (cell frame = mesh frame), no ICP
  // goal.cloud_count is within the topic's bound (dds::goal_problem, on_goal_).
  if (scene_.feature_nodes.empty()) {
    return fmt::format("scene '{}' has no feature points, a cloud goal needs its 'features'", scene_.name);
  }
  if (scene_.feature_nodes.size() > messages::kMaxFeatures) {
    return fmt::format("scene '{}' has {} feature points, the loop carries at most {}", scene_.name,
                       scene_.feature_nodes.size(), messages::kMaxFeatures);
  }
  cloud::PointCloud cloud;
  cloud.source = fmt::format("goal {} cloud", id);
  cloud.points.resize(3, goal.cloud_count);
  // Every point is finite (dds::goal_problem, on_goal_).
  for (std::uint32_t i = 0; i < goal.cloud_count; ++i) {
    const ipc::CloudPoint& p = goal.cloud[i];
    cloud.points.col(i) = Eigen::Vector3d(p.x_m, p.y_m, p.z_m) - mesh_origin_;  // cell → mesh frame
  }
  if (cloud.size() < options.min_points) {
    return fmt::format("cloud of {} points, a registration needs at least {}", cloud.size(),
                       options.min_points);
  }
  // The planner checks these too (cloud_target.cpp), with longer messages
  // than a reply carries: the same bounds, said briefly.
  const cloud::Aabb mesh_box = cloud::bounding_box(scene_.mesh.nodes);
  const double size = mesh_box.diagonal();
  const double offset = (cloud::centroid(cloud.points) - mesh_box.center()).norm();
  if (offset > options.max_centroid_offset * size) {
    return fmt::format(
        "cloud far from the organ: its centre is {:.3f} m from the mesh's, more than {:g} x the mesh size "
        "{:.3f} m (wrong frame or units?)",
        offset, options.max_centroid_offset, size);
  }
  const double extent = cloud::bounding_box(cloud.points).diagonal();
  if (extent > options.max_extent_ratio * size) {
    return fmt::format("cloud spans {:.3f} m, more than {:g} x the mesh size {:.3f} m (background or units?)",
                       extent, options.max_extent_ratio, size);
  }

  spdlog::info("goal {}: registering the FE model onto a cloud of {} points", id, cloud.size());
  try {
    target = planner::cloud_target(scene_, cloud, options);
  } catch (const std::exception& e) {
    spdlog::warn("goal {}: cloud target failed: {}", id, e.what());
    // Drop the "goal N cloud: " the planner's messages start with.
    std::string_view what = e.what();
    if (what.starts_with(cloud.source + ": ")) what.remove_prefix(cloud.source.size() + 2);
    return fmt::format("registration: {}", what);
  }
  const planner::TargetDiagnostics& d = target.diagnostics;
  spdlog::info(
      "goal {}: registration {} after {} iteration(s), Chamfer {:.2f} -> {:.2f} mm (cloud -> surface {:.2f} "
      "mm, max {:.2f} mm), {:.0f} ms; {} features, largest target displacement {:.1f} mm",
      id, planner::to_string(d.registration_stop), d.registration_iterations, 1e3 * d.chamfer_before.distance,
      1e3 * d.chamfer_after.distance, 1e3 * d.chamfer_after.a_to_b, 1e3 * d.chamfer_after.max_a_to_b,
      d.elapsed_ms, target.features.size(), 1e3 * target.max_displacement());
  if (spdlog::should_log(spdlog::level::debug)) {
    std::vector<double> history_mm;
    for (const double c : d.chamfer_history) history_mm.push_back(1e3 * c);
    spdlog::debug("goal {}: Chamfer per registration iterate [mm]: {:.3f}", id, fmt::join(history_mm, " "));
  }
  if (d.registration_stop == planner::RegistrationStop::kSolverFailed) {
    spdlog::warn("goal {}: {} (the best iterate is used)", id, d.registration_message);
  }
  return {};
}

void PlanningWorker::on_goal_(const messages::Goal& goal) {
  const std::uint64_t id = goal.request_id;
  const auto reject = [&](const std::string& why) {
    spdlog::warn("goal {} rejected: {}", id, why);
    reply_(id, false, fmt::format("goal rejected: {}", why));
  };
  // A goal is taken only where the loop takes its cycle (it never swaps
  // under an engaged gripper); elsewhere it would wait, and be applied
  // after a reset that is documented to drop goals.
  const auto mode = static_cast<messages::Mode>(exchange_.mode.load(std::memory_order_acquire));
  switch (mode) {
    case messages::Mode::kIdle:
    case messages::Mode::kPlanned:
      break;
    case messages::Mode::kFault:
      return reject("the cell is in fault (send reset first)");
    case messages::Mode::kConverged:
    case messages::Mode::kStalled:
      return reject(fmt::format("the cell is {} (send stop or reset first)", loop::to_string(mode)));
    default:
      return reject(
          fmt::format("the cell is {}, the gripper engaged (send stop first)", loop::to_string(mode)));
  }
  const bool cloud_goal = goal.key_point_count == 0 && goal.cloud_count > 0;
  if (goal.key_point_count == 0 && goal.cloud_count == 0) return reject("no key points and no cloud points");
  if (const std::string problem = dds::goal_problem(goal); !problem.empty()) {
    return reject(fmt::format("goal {}: {}", id, problem));
  }
  if (goal.arm_count < 1 || static_cast<int>(goal.arm_count) != num_arms_) {
    return reject(fmt::format("{} arms requested, the cell has {}", goal.arm_count, num_arms_));
  }
  // The goal's method is parsed here, once; the rest of the daemon holds the enum.
  const std::string method_name = text_of(goal.method);
  const std::optional<planner::GraspMethod> method =
      method_name.empty() ? config_.control.default_method : planner::parse_grasp_method(method_name);
  if (!method) {
    return reject(fmt::format("unknown method {} (expected {})", core::quote_token(method_name),
                              core::alternatives(planner::kGraspMethodNames)));
  }

  KeptGoal kept;
  kept.request_id = id;
  kept.arms = static_cast<int>(goal.arm_count);
  // `auto` is decided here, not at planning: the reply names the method
  // the plan will run, and an exact enumeration too large is refused now.
  try {
    kept.method = planner::resolve_grasp_method(*method, static_cast<int>(scene_.candidate_nodes.size()),
                                                kept.arms, planner::SelectionOptions{}.max_enumeration);
  } catch (const core::InputError& e) {
    return reject(e.what());
  }
  if (cloud_goal) {
    if (std::string why = cloud_target_(goal, kept.target); !why.empty()) return reject(why);
  } else {
    if (goal.cloud_count > 0) {
      spdlog::info("goal {}: {} key points given, its {} cloud points are ignored", id, goal.key_point_count,
                   goal.cloud_count);
    }
    std::vector<cloud::KeyPoint> key_points(goal.key_point_count);
    for (std::uint32_t i = 0; i < goal.key_point_count; ++i) {
      // Cell frame (the goal's) → mesh frame (the FE model's).
      const ipc::Vec3& c = goal.key_point_current_m[i];
      const ipc::Vec3& t = goal.key_point_target_m[i];
      key_points[i].current = Eigen::Vector3d(c.x, c.y, c.z) - mesh_origin_;
      key_points[i].target = Eigen::Vector3d(t.x, t.y, t.z) - mesh_origin_;
      key_points[i].line = static_cast<int>(i + 1);
    }
    try {
      kept.target = planner::key_point_target(scene_, key_points, fmt::format("goal {}", id));
    } catch (const core::InputError& e) {
      return reject(e.what());
    }
  }
  try {
    planner::require_feature_count(kept.target, kept.arms, "grasp selection");
  } catch (const core::InputError& e) {
    return reject(e.what());
  }
  if (kept.target.features.size() > messages::kMaxFeatures) {
    return reject(fmt::format("{} features, the loop carries at most {}", kept.target.features.size(),
                              messages::kMaxFeatures));
  }
  for (const planner::FeaturePoint& f : kept.target.features) {
    if (f.node < 0) return reject("a key point mapped to a non-node feature");
    kept.feature_nodes.push_back(f.node);
  }
  kept.in_feature_order = std::make_unique<messages::Goal>();
  messages::Goal& g = *kept.in_feature_order;
  g.request_id = id;
  g.arm_count = goal.arm_count;
  set_text(g.method, planner::to_string(kept.method));
  g.key_point_count = static_cast<std::uint32_t>(kept.target.features.size());
  for (std::size_t i = 0; i < kept.target.features.size(); ++i) {
    // Back to the cell frame: the cycle takes goals in it (CycleConfig::mesh_to_cell_m).
    g.key_point_current_m[i] = to_vec(kept.target.features[i].current + mesh_origin_);
    g.key_point_target_m[i] = to_vec(kept.target.features[i].target + mesh_origin_);
  }

  loop::CycleSetup setup = initial_setup(scene_, kept.arms);
  setup.feature_nodes = kept.feature_nodes;
  std::unique_ptr<CycleBundle> bundle;
  try {
    bundle = make_bundle(scene_, setup, cycle_config_, config_.realtime, next_serial_++);
  } catch (const std::exception& e) {
    return reject(fmt::format("model for its features: {}", e.what()));
  }
  bundle->goal = std::make_unique<messages::Goal>(g);
  bundle->origin = CycleBundle::Origin::kGoal;
  bundle->request_id = id;
  bundle->has_reply = true;
  bundle->reply.request_id = id;
  bundle->reply.accepted = true;
  if (cloud_goal) {
    const planner::TargetDiagnostics& d = kept.target.diagnostics;
    set_text(bundle->reply.reason,
             fmt::format(
                 "goal accepted: {} features (cloud of {} points registered: Chamfer {:.2f} -> {:.2f} mm), "
                 "method {}",
                 kept.feature_nodes.size(), goal.cloud_count, 1e3 * d.chamfer_before.distance,
                 1e3 * d.chamfer_after.distance, planner::to_string(kept.method)));
  } else {
    set_text(bundle->reply.reason, fmt::format("goal accepted: {} features, method {}",
                                               kept.feature_nodes.size(), planner::to_string(kept.method)));
  }
  if (cloud_goal) {
    spdlog::info("goal {} accepted: cloud of {} points -> the scene's {} features, method {}", id,
                 goal.cloud_count, kept.feature_nodes.size(), planner::to_string(kept.method));
  } else {
    spdlog::info("goal {} accepted: {} key points -> {} features, method {}", id, goal.key_point_count,
                 kept.feature_nodes.size(), planner::to_string(kept.method));
  }
  if (goals_.size() == kKeptGoals) goals_.erase(goals_.begin());
  goals_.push_back(std::move(kept));
  hand_over_(std::move(bundle));
}

void PlanningWorker::on_plan_request_(std::uint64_t request_id, std::uint64_t goal_id) {
  const auto found = std::find_if(goals_.rbegin(), goals_.rend(),
                                  [&](const KeptGoal& g) { return g.request_id == goal_id; });
  if (goal_id == 0 || found == goals_.rend()) {
    reply_(request_id, false, fmt::format("planning failed: goal {} is not known (send it again)", goal_id));
    return;
  }
  const KeptGoal& goal = *found;
  const auto start = std::chrono::steady_clock::now();
  planner::SelectionOptions options;
  options.arms = goal.arms;
  options.method = goal.method;
  options.linearisation = config_.control.linearisation;
  options.force_bound = config_.safety.max_grasp_force_n;
  planner::GraspPlan plan;
  try {
    plan = planner::plan_grasps(scene_, goal.target, options);
  } catch (const std::exception& e) {
    spdlog::error("plan {}: {}", request_id, e.what());
    reply_(request_id, false, fmt::format("planning failed: {}", e.what()));
    return;
  }
  auto message = std::make_unique<messages::GraspPlan>();
  messages::GraspPlan& m = *message;
  m.time_ns = now_ns();
  m.request_id = request_id;
  set_text(m.method, planner::to_string(plan.method));
  m.arm_count = static_cast<std::uint32_t>(plan.arms);
  for (int a = 0; a < plan.arms && a < static_cast<int>(messages::kMaxArms); ++a) {
    m.chosen_nodes[static_cast<std::size_t>(a)] =
        static_cast<std::uint32_t>(plan.chosen.tags[static_cast<std::size_t>(a)]);
  }
  m.ranking_count =
      static_cast<std::uint32_t>(std::min<std::size_t>(plan.ranking.size(), messages::kMaxRanking));
  for (std::uint32_t r = 0; r < m.ranking_count; ++r) {
    const planner::RankedGrasp& g = plan.ranking[r];
    for (std::size_t a = 0; a < g.tags.size() && a < messages::kMaxArms; ++a) {
      m.ranking[r].nodes[a] = static_cast<std::uint32_t>(g.tags[a]);
    }
    m.ranking[r].predicted_error = g.predicted_error;
  }
  m.compliance_ms = plan.timing.compliance_ms;
  m.selection_ms = plan.timing.selection_ms;

  loop::CycleSetup setup;
  setup.grasp_nodes = plan.chosen.nodes;
  setup.feature_nodes = goal.feature_nodes;
  std::unique_ptr<CycleBundle> bundle;
  try {
    bundle = make_bundle(scene_, setup, cycle_config_, config_.realtime, next_serial_++);
  } catch (const std::exception& e) {
    reply_(request_id, false, fmt::format("planning failed: model for the chosen grasp: {}", e.what()));
    return;
  }
  m.total_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  bundle->goal = std::make_unique<messages::Goal>(*goal.in_feature_order);
  bundle->plan = std::make_unique<messages::GraspPlan>(m);
  bundle->origin = CycleBundle::Origin::kPlan;
  bundle->request_id = request_id;
  if (!channels_.plans.try_push(m, m.time_ns))
    spdlog::warn("plan {}: DDS queue full, not published", request_id);
  channels_.wakeup.notify();
  spdlog::info("plan {}: method {}, grasp node(s) {}, predicted e_f {:.4g} m^2, {:.1f} ms", request_id,
               planner::to_string(plan.method), fmt::join(plan.chosen.tags, ","), plan.chosen.predicted_error,
               m.total_ms);
  hand_over_(std::move(bundle));
}

}  // namespace softgrasp::daemon
