#include "planning_worker.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <exception>

#include "libfem/errors.hpp"
#include "planner/grasp_selection.hpp"
#include "planner/key_points.hpp"
#include "rt/clock.hpp"
#include "rt/realtime.hpp"

namespace softgrasp::daemon {
namespace {

using namespace std::chrono_literals;

void set_text(messages::BoundedText& out, std::string_view text) noexcept {
  const std::size_t n = std::min<std::size_t>(text.size(), out.chars.size() - 1);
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
                                         const messages::RealtimeSettings& realtime, std::uint64_t serial) {
  auto bundle = std::make_unique<CycleBundle>();
  bundle->serial = serial;
  bundle->cycle = std::make_unique<loop::ControlCycle>(scene, setup, config);
  if (config.compliance == loop::ComplianceMode::kAsynchronous) {
    loop::UpdaterOptions options;
    const int priority = realtime.factorization_priority;
    const messages::RealtimePolicy policy = realtime.policy;
    options.on_thread_start = [priority, policy] {
      try {
        if (priority > 0) (void)rt::apply_worker_priority(priority, messages::RealtimePolicy::kBestEffort);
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

PlanningWorker::PlanningWorker(const messages::CellConfig& config, const fem::Scene& scene,
                               const loop::CycleConfig& cycle_config, CycleExchange& exchange,
                               dds::BridgeChannels& channels)
    : config_(config),
      scene_(scene),
      cycle_config_(cycle_config),
      exchange_(exchange),
      channels_(channels),
      num_arms_(static_cast<int>(config.channels.arm_state.size())) {}

PlanningWorker::~PlanningWorker() { stop(); }

std::vector<fem::Index> PlanningWorker::placeholder_grasps_(int arms) const {
  if (static_cast<int>(scene_.candidate_nodes.size()) < arms) {
    throw loop::LoopConfigError(fmt::format("scene '{}': {} candidate nodes, the cell has {} arms",
                                            scene_.name, scene_.candidate_nodes.size(), arms));
  }
  return {scene_.candidate_nodes.begin(), scene_.candidate_nodes.begin() + arms};
}

std::unique_ptr<CycleBundle> PlanningWorker::initial_bundle() {
  loop::CycleSetup setup;
  setup.grasp_nodes = placeholder_grasps_(num_arms_);
  return make_bundle(scene_, setup, cycle_config_, config_.realtime, next_serial_++);
}

void PlanningWorker::start() {
  goal_seq_ = channels_.goal.sequence();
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
  if (channels_.goal.sequence() != goal_seq_) {
    auto goal = std::make_unique<messages::Goal>();
    std::uint64_t seq = 0;
    if (channels_.goal.read(*goal, &seq)) {
      goal_seq_ = seq;
      on_goal_(*goal);
    }
  }
  const std::uint64_t requests = exchange_.plan_requests.load(std::memory_order_acquire);
  if (requests != plan_requests_seen_) {
    plan_requests_seen_ = requests;
    on_plan_request_(exchange_.plan_request_id.load(std::memory_order_relaxed));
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
  // A pending bundle the loop has not taken yet (it is engaged) is replaced.
  delete exchange_.pending.exchange(bundle.release(), std::memory_order_acq_rel);
}

void PlanningWorker::on_goal_(const messages::Goal& goal) {
  const std::uint64_t id = goal.request_id;
  const auto reject = [&](const std::string& why) {
    spdlog::warn("goal {} rejected: {}", id, why);
    reply_(id, false, fmt::format("goal rejected: {}", why));
  };
  if (goal.key_point_count == 0) {
    return reject(goal.cloud_count > 0
                      ? "point-cloud goals are not handled by softgraspd yet (send key points)"
                      : "no key points");
  }
  if (goal.key_point_count > messages::kMaxFeatures) return reject("too many key points");
  if (goal.arm_count < 1 || static_cast<int>(goal.arm_count) != num_arms_) {
    return reject(fmt::format("{} arms requested, the cell has {}", goal.arm_count, num_arms_));
  }
  std::string method = text_of(goal.method);
  if (method.empty()) method = config_.control.default_method;
  if (!planner::parse_grasp_method(method)) return reject(fmt::format("unknown method '{}'", method));

  KeptGoal kept;
  kept.request_id = id;
  kept.arms = static_cast<int>(goal.arm_count);
  kept.method = method;
  std::vector<planner::KeyPoint> key_points(goal.key_point_count);
  for (std::uint32_t i = 0; i < goal.key_point_count; ++i) {
    const ipc::Vec3& c = goal.key_point_current_m[i];
    const ipc::Vec3& t = goal.key_point_target_m[i];
    key_points[i].current = {c.x, c.y, c.z};
    key_points[i].target = {t.x, t.y, t.z};
    key_points[i].line = static_cast<int>(i + 1);
  }
  try {
    kept.target = planner::key_point_target(scene_, key_points, fmt::format("goal {}", id));
    planner::require_feature_count(kept.target, kept.arms, "grasp selection");
  } catch (const fem::InputError& e) {
    return reject(e.what());
  }
  for (const planner::FeaturePoint& f : kept.target.features) {
    if (f.node < 0) return reject("a key point mapped to a non-node feature");
    kept.feature_nodes.push_back(f.node);
  }
  kept.in_feature_order = std::make_unique<messages::Goal>();
  messages::Goal& g = *kept.in_feature_order;
  g.request_id = id;
  g.arm_count = goal.arm_count;
  set_text(g.method, method);
  g.key_point_count = static_cast<std::uint32_t>(kept.target.features.size());
  for (std::size_t i = 0; i < kept.target.features.size(); ++i) {
    g.key_point_current_m[i] = to_vec(kept.target.features[i].current);
    g.key_point_target_m[i] = to_vec(kept.target.features[i].target);
  }

  loop::CycleSetup setup;
  setup.grasp_nodes = placeholder_grasps_(kept.arms);
  setup.feature_nodes = kept.feature_nodes;
  std::unique_ptr<CycleBundle> bundle;
  try {
    bundle = make_bundle(scene_, setup, cycle_config_, config_.realtime, next_serial_++);
  } catch (const std::exception& e) {
    return reject(fmt::format("model for its features: {}", e.what()));
  }
  bundle->goal = std::make_unique<messages::Goal>(g);
  spdlog::info("goal {} accepted: {} key points -> {} features, method {}", id, goal.key_point_count,
               kept.feature_nodes.size(), method);
  goal_ = std::move(kept);
  hand_over_(std::move(bundle));
  reply_(id, true, fmt::format("goal accepted: {} features", goal_->feature_nodes.size()));
}

void PlanningWorker::on_plan_request_(std::uint64_t request_id) {
  if (!goal_) {
    reply_(request_id, false, "planning failed: no goal");
    return;
  }
  const auto start = std::chrono::steady_clock::now();
  planner::SelectionOptions options;
  options.arms = goal_->arms;
  options.method = planner::grasp_method_from_string(goal_->method);
  options.force_bound = config_.safety.max_grasp_force_n;
  planner::GraspPlan plan;
  try {
    plan = planner::plan_grasps(scene_, goal_->target, options);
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
  setup.feature_nodes = goal_->feature_nodes;
  std::unique_ptr<CycleBundle> bundle;
  try {
    bundle = make_bundle(scene_, setup, cycle_config_, config_.realtime, next_serial_++);
  } catch (const std::exception& e) {
    reply_(request_id, false, fmt::format("planning failed: model for the chosen grasp: {}", e.what()));
    return;
  }
  m.total_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  bundle->goal = std::make_unique<messages::Goal>(*goal_->in_feature_order);
  bundle->plan = std::make_unique<messages::GraspPlan>(m);
  if (!channels_.plans.try_push(m, m.time_ns))
    spdlog::warn("plan {}: DDS queue full, not published", request_id);
  channels_.wakeup.notify();
  spdlog::info("plan {}: method {}, grasp node(s) {}, predicted e_f {:.4g} m^2, {:.1f} ms", request_id,
               planner::to_string(plan.method), fmt::join(plan.chosen.tags, ","), plan.chosen.predicted_error,
               m.total_ms);
  hand_over_(std::move(bundle));
}

}  // namespace softgrasp::daemon
