// PlanningWorker (softgraspd's planning thread) in process: goals written to
// the bridge's goal slot, replies read from the exchange, the cycles it
// hands over taken from `pending` as the loop would. No DDS, no loop thread.
// Point-cloud goals (docs/daemon.md, "Goals, plans and swapping cycles"):
// the shipped liver cloud is accepted with the scene's features as the
// loop's features and the target of the registration; bad clouds are
// rejected with a reply that says what was wrong.

#include "planning_worker.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "cycle_bundle.hpp"
#include "softgrasp/cloud/key_points.hpp"
#include "softgrasp/cloud/point_cloud_io.hpp"
#include "softgrasp/config/cell_config_loader.hpp"
#include "softgrasp/dds/bridge.hpp"
#include "softgrasp/dds/sample_text.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/loop/control_cycle.hpp"
#include "softgrasp/messages/goal_cloud.hpp"
#include "softgrasp/messages/samples.hpp"
#include "softgrasp/planner/targets.hpp"

namespace {

using namespace softgrasp;
using namespace std::chrono_literals;
using ::testing::HasSubstr;
using ::testing::StartsWith;

const std::string kSource = SOFTGRASP_SOURCE_DIR;
const std::string kCloud = kSource + "/config/targets/liver_lift_cloud.ply";
const std::string kKeyPoints = kSource + "/config/targets/liver_lift_keypoints.csv";

/// The shipped cloud as `softgrasp goal --target-cloud` sends it: thinned by
/// a fixed stride to the topic's bound (6,000 → 3,000 points), float.
std::unique_ptr<messages::Goal> cloud_goal(std::uint64_t id) {
  auto g = std::make_unique<messages::Goal>();
  g->request_id = id;
  g->arm_count = 1;
  (void)messages::fill_goal_cloud(cloud::read_point_cloud(kCloud).points, *g);
  return g;
}

/// The shipped key points as `softgrasp goal --target-keypoints` sends them.
std::unique_ptr<messages::Goal> key_point_goal(std::uint64_t id) {
  auto g = std::make_unique<messages::Goal>();
  g->request_id = id;
  const auto points = cloud::read_key_points(kKeyPoints);
  g->key_point_count = static_cast<std::uint32_t>(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    g->key_point_current_m[i] = {points[i].current.x(), points[i].current.y(), points[i].current.z()};
    g->key_point_target_m[i] = {points[i].target.x(), points[i].target.y(), points[i].target.z()};
  }
  return g;
}

/// The goal's cloud as the planner's PointCloud (the worker's conversion).
cloud::PointCloud as_cloud(const messages::Goal& g) {
  cloud::PointCloud c;
  c.source = "test";
  c.points.resize(3, g.cloud_count);
  for (std::uint32_t i = 0; i < g.cloud_count; ++i)
    c.points.col(i) = Eigen::Vector3d(g.cloud[i].x_m, g.cloud[i].y_m, g.cloud[i].z_m);
  return c;
}

/// Waits for the answer to request `id`: a rejection the worker queued,
/// or the reply of the bundle it handed over (which the loop sends when it
/// takes the bundle; left pending here).
std::optional<messages::CommandReply> answer_to(daemon::CycleExchange& exchange, std::uint64_t id,
                                                std::chrono::seconds timeout = 30s) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  messages::CommandReply r;
  while (std::chrono::steady_clock::now() < until) {
    while (exchange.replies.try_pop(r)) {
      if (r.request_id == id) return r;
    }
    const daemon::CycleBundle* pending = exchange.pending.load();
    if (pending != nullptr && pending->request_id == id && pending->has_reply) return pending->reply;
    std::this_thread::sleep_for(2ms);
  }
  return std::nullopt;
}

/// Queues the goal for the worker and waits for its answer.
std::optional<messages::CommandReply> send_goal(dds::BridgeChannels& channels,
                                                daemon::CycleExchange& exchange, const messages::Goal& goal,
                                                std::chrono::seconds timeout = 30s) {
  EXPECT_TRUE(channels.goals.try_push(goal));
  return answer_to(exchange, goal.request_id, timeout);
}

class PlanningWorkerTest : public ::testing::Test {
 protected:
  PlanningWorkerTest()
      : config_(config::load_cell_config(kSource + "/config/cells/mock_liver.yaml")),
        scene_(fem::load_scene(config_.scene_file)),
        cycle_config_(loop::cycle_config_from(config_)),
        channels_(std::make_unique<dds::BridgeChannels>()) {
    // No updater threads: the cycles are built and inspected, never stepped.
    cycle_config_.compliance = loop::ComplianceMode::kSynchronous;
    worker_ = std::make_unique<daemon::PlanningWorker>(config_, scene_, cycle_config_, exchange_, *channels_);
    worker_->start();
  }
  ~PlanningWorkerTest() override { worker_->stop(); }

  /// Writes the goal and waits for the worker's reply to it.
  std::optional<messages::CommandReply> send(const messages::Goal& goal) {
    return send_goal(*channels_, exchange_, goal);
  }
  /// The bundle handed to the loop, taken as the loop takes it (null: none).
  std::unique_ptr<daemon::CycleBundle> take_pending() {
    return std::unique_ptr<daemon::CycleBundle>(exchange_.pending.exchange(nullptr));
  }
  static std::string reason(const messages::CommandReply& r) { return std::string(r.reason.chars.data()); }

  /// A bad cloud goal is rejected, its reply contains `needle`, and no cycle is handed over.
  void expect_rejected(const messages::Goal& goal, const std::string& needle) {
    const auto r = send(goal);
    ASSERT_TRUE(r.has_value()) << "no reply to goal " << goal.request_id;
    EXPECT_FALSE(r->accepted) << reason(*r);
    EXPECT_THAT(reason(*r), StartsWith("goal rejected: "));
    EXPECT_THAT(reason(*r), HasSubstr(needle));
    EXPECT_EQ(take_pending(), nullptr) << "a rejected goal handed a cycle over";
  }

  config::CellConfig config_;
  fem::Scene scene_;
  loop::CycleConfig cycle_config_;
  daemon::CycleExchange exchange_;
  std::unique_ptr<dds::BridgeChannels> channels_;
  std::unique_ptr<daemon::PlanningWorker> worker_;
};

// A goal is answered at once in every mode: taken in idle and planned,
// rejected with the mode and what to do in any other (it used to wait
// unanswered, and was applied after a reset that drops goals).
TEST_F(PlanningWorkerTest, GoalOutsideIdleOrPlannedIsRejectedAtOnce) {
  const auto goal = cloud_goal(21);
  const std::pair<messages::Mode, const char*> cases[] = {
      {messages::Mode::kFault, "the cell is in fault (send reset first)"},
      {messages::Mode::kConverged, "the cell is converged (send stop or reset first)"},
      {messages::Mode::kStalled, "the cell is stalled (send stop or reset first)"},
      {messages::Mode::kManipulating, "the cell is manipulating, the gripper engaged (send stop first)"},
      {messages::Mode::kApproaching, "the cell is approaching, the gripper engaged (send stop first)"},
      {messages::Mode::kPaused, "the cell is paused, the gripper engaged (send stop first)"},
  };
  for (const auto& [mode, why] : cases) {
    exchange_.mode = static_cast<std::uint8_t>(mode);
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = send(*goal);
    ASSERT_TRUE(r.has_value()) << "no reply in mode " << static_cast<int>(mode);
    EXPECT_FALSE(r->accepted);
    EXPECT_EQ(reason(*r), std::string("goal rejected: ") + why);
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s) << "answered before any registration";
    EXPECT_EQ(take_pending(), nullptr) << "nothing may wait to be applied later";
  }
}

// A bundle the loop refuses (the cell left idle/planned while the goal was
// being prepared) is answered as rejected and deleted; one still pending
// when a newer goal is ready is answered as superseded.
TEST_F(PlanningWorkerTest, RefusedAndSupersededBundlesAreAnswered) {
  const auto first = cloud_goal(31);
  const auto r1 = send(*first);
  ASSERT_TRUE(r1 && r1->accepted);
  // As the loop does in a mode that does not take cycles.
  daemon::CycleBundle* pending = exchange_.pending.exchange(nullptr);
  ASSERT_NE(pending, nullptr);
  pending->refused_in = messages::Mode::kApproaching;
  exchange_.refused.store(pending);
  const auto refused = answer_to(exchange_, 31);
  ASSERT_TRUE(refused.has_value());
  EXPECT_FALSE(refused->accepted);
  EXPECT_EQ(reason(*refused),
            "goal rejected: the cell is in mode approaching now (taken only in idle or planned)");
  for (int i = 0; i < 1000 && exchange_.refused.load() != nullptr; ++i) std::this_thread::sleep_for(2ms);
  EXPECT_EQ(exchange_.refused.load(), nullptr) << "the refused bundle was not collected";

  // Two goals back to back, no loop taking the first: the first is
  // superseded while pending, and told so; the second is in the hand-over.
  auto a = cloud_goal(41);
  auto b = cloud_goal(42);
  ASSERT_TRUE(channels_->goals.try_push(*a));
  ASSERT_TRUE(channels_->goals.try_push(*b));
  std::optional<messages::CommandReply> ra;
  const auto until = std::chrono::steady_clock::now() + 60s;
  messages::CommandReply r;
  while (!ra && std::chrono::steady_clock::now() < until) {
    while (exchange_.replies.try_pop(r)) {
      if (r.request_id == 41) ra = r;
    }
    std::this_thread::sleep_for(2ms);
  }
  ASSERT_TRUE(ra.has_value()) << "the first of two goals was never answered";
  EXPECT_FALSE(ra->accepted);
  EXPECT_EQ(reason(*ra), "goal rejected: superseded by goal 42 before it was in force");
  const auto rb = answer_to(exchange_, 42);
  ASSERT_TRUE(rb.has_value());
  EXPECT_TRUE(rb->accepted) << reason(*rb);
  const auto bundle = take_pending();
  ASSERT_NE(bundle, nullptr);
  EXPECT_EQ(bundle->request_id, 42u);
}

TEST_F(PlanningWorkerTest, CloudGoalGivesTheSceneFeaturesWithTheRegisteredTarget) {
  const auto goal = cloud_goal(11);
  ASSERT_EQ(goal->cloud_count, 3000u);
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = send(*goal);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(r.has_value());
  ASSERT_TRUE(r->accepted) << reason(*r);
  const std::size_t n_f = scene_.feature_nodes.size();
  ASSERT_EQ(n_f, 75u);
  EXPECT_THAT(reason(*r), StartsWith("goal accepted: 75 features"));
  EXPECT_THAT(reason(*r), HasSubstr("Chamfer"));
  std::fprintf(stderr, "[cloud goal] %s (%.0f ms to the reply)\n", reason(*r).c_str(), ms);

  const auto bundle = take_pending();
  ASSERT_NE(bundle, nullptr);
  ASSERT_NE(bundle->goal, nullptr);
  EXPECT_EQ(bundle->plan, nullptr);
  const messages::Goal& g = *bundle->goal;
  EXPECT_EQ(g.request_id, 11u);
  // The loop's features are the scene's, in its order: the camera reports
  // them as key points with their mesh node tags as ids.
  ASSERT_EQ(g.key_point_count, n_f);
  ASSERT_EQ(bundle->cycle->num_features(), static_cast<int>(n_f));
  for (std::size_t i = 0; i < n_f; ++i) {
    const fem::Index node = scene_.feature_nodes[i];
    EXPECT_EQ(bundle->cycle->feature_ids()[i], static_cast<std::uint32_t>(scene_.mesh.node_tags[node]));
  }
  // Targets: the registration of the FE model onto the goal's cloud, read
  // at the feature nodes; current: the rest positions.
  const planner::FeatureTarget expected = planner::cloud_target(scene_, as_cloud(*goal));
  double largest = 0.0;
  for (std::size_t i = 0; i < n_f; ++i) {
    const fem::Index node = scene_.feature_nodes[i];
    const Eigen::Vector3d rest = scene_.mesh.nodes.col(node);
    const Eigen::Vector3d target(g.key_point_target_m[i].x, g.key_point_target_m[i].y,
                                 g.key_point_target_m[i].z);
    const Eigen::Vector3d current(g.key_point_current_m[i].x, g.key_point_current_m[i].y,
                                  g.key_point_current_m[i].z);
    EXPECT_LT((current - rest).norm(), 1e-12) << "feature " << i;
    EXPECT_LT((target - expected.features[i].target).norm(), 1e-9) << "feature " << i;
    largest = std::max(largest, (target - rest).norm());
  }
  // The cloud is the liver lifted 24.2 mm at its features (config/targets/README.md);
  // the registration recovers it to within a few mm.
  EXPECT_GT(largest, 0.020);
  EXPECT_LT(largest, 0.029);

  // Planning the cloud goal: the lift was made by a force on node tag 284.
  exchange_.plan_request_id.store(12);
  exchange_.plan_request_goal.store(11);  // the goal of the cycle that asked
  exchange_.plan_requests.fetch_add(1);
  messages::GraspPlan plan;
  bool published = false;
  const auto until = std::chrono::steady_clock::now() + 30s;
  while (!(published = channels_->plans.try_pop(plan)) && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(2ms);
  ASSERT_TRUE(published) << "no GraspPlan published";
  EXPECT_EQ(plan.request_id, 12u);
  EXPECT_EQ(plan.arm_count, 1u);
  EXPECT_EQ(plan.chosen_nodes[0], 284u);
  std::unique_ptr<daemon::CycleBundle> planned;
  while (!(planned = take_pending()) && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(2ms);
  ASSERT_NE(planned, nullptr);
  ASSERT_NE(planned->goal, nullptr);
  ASSERT_NE(planned->plan, nullptr);
  EXPECT_EQ(planned->goal->key_point_count, n_f);
  EXPECT_EQ(planned->cycle->num_features(), static_cast<int>(n_f));
  ASSERT_EQ(planned->cycle->grasp_ids().size(), 1u);
  EXPECT_EQ(planned->cycle->grasp_ids()[0], 284u);
}

TEST_F(PlanningWorkerTest, EmptyGoalIsRejected) {
  messages::Goal empty;
  empty.request_id = 21;
  expect_rejected(empty, "no key points and no cloud points");
}

TEST_F(PlanningWorkerTest, CloudWithNaNIsRejectedNamingThePoint) {
  auto goal = cloud_goal(22);
  goal->cloud[5].y_m = std::numeric_limits<float>::quiet_NaN();
  goal->cloud[9].x_m = std::numeric_limits<float>::infinity();
  expect_rejected(*goal, "goal 22: cloud[5].y is NaN");
}

TEST_F(PlanningWorkerTest, KeyPointWithNaNIsRejectedNamingTheField) {
  auto goal = key_point_goal(17);
  goal->key_point_target_m[3].y = std::numeric_limits<double>::quiet_NaN();
  expect_rejected(*goal, "goal 17: key_point_target_m[3].y is NaN");
}

TEST_F(PlanningWorkerTest, CloudFarFromTheOrganIsRejected) {
  auto goal = cloud_goal(23);
  for (std::uint32_t i = 0; i < goal->cloud_count; ++i) goal->cloud[i].x_m += 1.0F;  // a metre off
  expect_rejected(*goal, "cloud far from the organ");
}

TEST_F(PlanningWorkerTest, CloudInMillimetresIsRejected) {
  auto goal = cloud_goal(24);
  for (std::uint32_t i = 0; i < goal->cloud_count; ++i) {
    goal->cloud[i] = {1e3F * goal->cloud[i].x_m, 1e3F * goal->cloud[i].y_m, 1e3F * goal->cloud[i].z_m};
  }
  const auto r = send(*goal);
  ASSERT_TRUE(r.has_value());
  EXPECT_FALSE(r->accepted);
  EXPECT_THAT(reason(*r), HasSubstr("units?"));
  EXPECT_EQ(take_pending(), nullptr);
}

TEST_F(PlanningWorkerTest, TooFewCloudPointsAreRejected) {
  auto goal = cloud_goal(25);
  goal->cloud_count = 5;
  expect_rejected(*goal, "cloud of 5 points, a registration needs at least 10");
}

TEST_F(PlanningWorkerTest, CloudOverTheTopicBoundIsRejected) {
  auto goal = cloud_goal(26);
  goal->cloud_count = messages::kMaxGoalPoints + 1;
  expect_rejected(*goal, "goal 26: 4097 cloud points, more than the 4096 a goal carries");
}

TEST_F(PlanningWorkerTest, CloudTheModelCannotFitIsRejected) {
  // Twice the liver's size about its centre: plausible for the frame and
  // units checks, but no deformation of the held organ explains it.
  auto goal = cloud_goal(27);
  const cloud::PointCloud c = as_cloud(*goal);
  const Eigen::Vector3d centre = cloud::centroid(c.points);
  for (std::uint32_t i = 0; i < goal->cloud_count; ++i) {
    const Eigen::Vector3d p = centre + 2.0 * (c.points.col(i) - centre);
    goal->cloud[i] = {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
  }
  expect_rejected(*goal, "registration: the FE model could not be fitted to the cloud");
  // The reply carries the figures that say how badly (bounded text: 159 characters).
  const auto r = send(*goal);
  ASSERT_TRUE(r.has_value());
  EXPECT_THAT(reason(*r), HasSubstr("mean cloud-to-surface distance"));
  EXPECT_THAT(reason(*r),
              ::testing::MatchesRegex(".* [0-9.]+ mm after registration \\(limit [0-9.]+ mm\\).*"));
}

TEST_F(PlanningWorkerTest, CloudGoalWithTheWrongArmCountIsRejected) {
  auto goal = cloud_goal(28);
  goal->arm_count = 2;
  expect_rejected(*goal, "2 arms requested, the cell has 1");
}

// The goal's method is parsed once, where the worker takes the goal in: an
// unknown one is rejected naming the choices, none takes the cell's
// control.default_method, and the cycle gets the parsed method's name.
TEST_F(PlanningWorkerTest, GoalMethodIsParsedWhereTheGoalIsTakenIn) {
  auto bad = cloud_goal(29);
  dds::set_text(bad->method, "best");
  expect_rejected(*bad, "unknown method 'best' (expected auto, exact, sparse, paper or distance)");

  // The method name the handed-over cycle's goal carries, for a goal naming `method`.
  const auto method_taken = [&](std::uint64_t id, std::string_view method) -> std::string {
    auto goal = cloud_goal(id);
    dds::set_text(goal->method, method);
    const auto r = send(*goal);
    if (!r || !r->accepted) return "not accepted: " + (r ? reason(*r) : std::string("no reply"));
    const auto bundle = take_pending();
    if (bundle == nullptr || bundle->goal == nullptr) return "no cycle handed over";
    return std::string(dds::text_of(bundle->goal->method));
  };
  // automatic is resolved by the problem's size (C(n_c, 1) subsets: exact).
  EXPECT_EQ(method_taken(30, "automatic"), "exact");
  EXPECT_EQ(config_.control.default_method, planner::GraspMethod::kExact);
  EXPECT_EQ(method_taken(34, ""), "exact");
  EXPECT_EQ(method_taken(35, "sparse"), "sparse");
}

// The reply names the method the plan will run, never "auto": an operator
// reads from it what the daemon does.
TEST_F(PlanningWorkerTest, GoalReplyNamesTheMethodThePlanWillRun) {
  for (const char* method : {"auto", ""}) {
    auto goal = cloud_goal(std::string_view(method).empty() ? 36 : 37);
    dds::set_text(goal->method, method);
    const auto r = send(*goal);
    ASSERT_TRUE(r && r->accepted) << (r ? reason(*r) : "no reply");
    EXPECT_THAT(reason(*r), ::testing::EndsWith(", method exact")) << method;
    (void)take_pending();
  }
  auto paper = cloud_goal(38);
  dds::set_text(paper->method, "paper");
  const auto r = send(*paper);
  ASSERT_TRUE(r && r->accepted) << (r ? reason(*r) : "no reply");
  EXPECT_THAT(reason(*r), ::testing::EndsWith(", method paper"));
}

TEST_F(PlanningWorkerTest, RejectedCloudGoalKeepsThePreviousGoal) {
  // A key-point goal, then a bad cloud goal: planning still plans the first.
  const auto kp = key_point_goal(31);
  const auto r = send(*kp);
  ASSERT_TRUE(r && r->accepted) << (r ? reason(*r) : "no reply");
  EXPECT_EQ(reason(*r), "goal accepted: 8 features, method exact");
  ASSERT_NE(take_pending(), nullptr);
  auto bad = cloud_goal(32);
  bad->cloud_count = 3;
  expect_rejected(*bad, "at least 10");
  exchange_.plan_request_id.store(33);
  exchange_.plan_request_goal.store(31);
  exchange_.plan_requests.fetch_add(1);
  const auto until = std::chrono::steady_clock::now() + 30s;
  std::unique_ptr<daemon::CycleBundle> planned;
  while (!(planned = take_pending()) && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(2ms);
  ASSERT_NE(planned, nullptr);
  ASSERT_NE(planned->goal, nullptr);
  EXPECT_EQ(planned->goal->request_id, 31u);
  EXPECT_EQ(planned->cycle->num_features(), 8);
}

// The goal arrives in the cell frame: with the mesh's origin at O in the
// cell, a goal shifted by O selects the same features as the unshifted goal
// in a cell with O = 0, and the cycle gets it back in the cell frame.
TEST_F(PlanningWorkerTest, GoalsAreInTheCellFrameShiftedByTheMeshOrigin) {
  const Eigen::Vector3d origin(0.5, -0.2, 0.1);
  const auto points = cloud::read_key_points(kKeyPoints);
  const auto key_point_goal = [&](std::uint64_t id, const Eigen::Vector3d& shift) {
    messages::Goal g;
    g.request_id = id;
    g.key_point_count = static_cast<std::uint32_t>(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d c = points[i].current + shift;
      const Eigen::Vector3d t = points[i].target + shift;
      g.key_point_current_m[i] = {c.x(), c.y(), c.z()};
      g.key_point_target_m[i] = {t.x(), t.y(), t.z()};
    }
    return g;
  };
  const auto r0 = send(key_point_goal(41, Eigen::Vector3d::Zero()));
  ASSERT_TRUE(r0 && r0->accepted) << (r0 ? reason(*r0) : "no reply");
  const auto at_zero = take_pending();
  ASSERT_NE(at_zero, nullptr);

  loop::CycleConfig shifted = cycle_config_;
  shifted.mesh_to_cell_m = {origin.x(), origin.y(), origin.z()};
  daemon::CycleExchange exchange;
  auto channels = std::make_unique<dds::BridgeChannels>();
  daemon::PlanningWorker worker(config_, scene_, shifted, exchange, *channels);
  worker.start();
  const auto ask = [&](const messages::Goal& g) { return send_goal(*channels, exchange, g); };
  const auto r1 = ask(key_point_goal(42, origin));
  ASSERT_TRUE(r1 && r1->accepted) << (r1 ? reason(*r1) : "no reply");
  const std::unique_ptr<daemon::CycleBundle> at_origin(exchange.pending.exchange(nullptr));
  ASSERT_NE(at_origin, nullptr);
  ASSERT_EQ(at_origin->goal->key_point_count, at_zero->goal->key_point_count);
  for (std::uint32_t i = 0; i < at_zero->goal->key_point_count; ++i) {
    const auto& a = at_zero->goal->key_point_target_m[i];
    const auto& b = at_origin->goal->key_point_target_m[i];
    EXPECT_NEAR(b.x - a.x, origin.x(), 1e-12);
    EXPECT_NEAR(b.y - a.y, origin.y(), 1e-12);
    EXPECT_NEAR(b.z - a.z, origin.z(), 1e-12);
  }
  EXPECT_NEAR((at_origin->cycle->grasp_point_cell(0) - at_zero->cycle->grasp_point_cell(0) - origin).norm(),
              0.0, 1e-12);

  // A cloud in the mesh frame is 0.55 m from the organ in this cell; shifted, it registers.
  auto cloud = cloud_goal(43);
  const auto far = ask(*cloud);
  ASSERT_TRUE(far.has_value());
  EXPECT_FALSE(far->accepted);
  EXPECT_THAT(reason(*far), HasSubstr("far from the organ"));
  cloud->request_id = 44;
  for (std::uint32_t i = 0; i < cloud->cloud_count; ++i) {
    cloud->cloud[i].x_m += static_cast<float>(origin.x());
    cloud->cloud[i].y_m += static_cast<float>(origin.y());
    cloud->cloud[i].z_m += static_cast<float>(origin.z());
  }
  const auto near = ask(*cloud);
  ASSERT_TRUE(near.has_value());
  EXPECT_TRUE(near->accepted) << reason(*near);
  worker.stop();
}

}  // namespace
