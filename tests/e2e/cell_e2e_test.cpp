// End to end: softgraspd + cell_sim_peer
// (camera and arm on shm, a Neo-Hookean world: one peer process playing
// both, or `--role arm` and `--role camera` as two) + this process as the
// DDS operator/subscriber on loopback. Each test writes its own cell config
// (unique cell name → unique shm segments; unique DDS topic prefix) into a
// temp dir. Every wait is bounded; ChildProcess kills a child left running.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "softgrasp/cloud/key_points.hpp"
#include "softgrasp/cloud/point_cloud_io.hpp"
#include "softgrasp/dds/endpoint.hpp"
#include "softgrasp/dds/participant.hpp"
#include "softgrasp/dds/sample_text.hpp"
#include "softgrasp/dds/topic_traits.hpp"
#include "softgrasp/ipc/latest_value_channel.hpp"
#include "softgrasp/ipc/payloads.hpp"
#include "softgrasp/ipc/segment_name.hpp"
#include "softgrasp/messages/goal_cloud.hpp"
#include "softgrasp/messages/samples.hpp"
#include "support/child_process.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using namespace softgrasp;
using dds::test::ChildProcess;
using Clock = std::chrono::steady_clock;

const std::string kSource = SOFTGRASP_SOURCE_DIR;
const std::string kKeyPoints = kSource + "/config/targets/liver_lift_keypoints.csv";
const std::string kCloud = kSource + "/config/targets/liver_lift_cloud.ply";

std::string text(const messages::BoundedText& t) { return std::string(dds::text_of(t)); }

/// The whole text of a file ("" if it cannot be read).
std::string file_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Replaces the value of the first line whose key (after indentation) is `key`.
std::string replace_line(std::string yaml, const std::string& key, const std::string& value) {
  std::size_t line = 0;
  while (line < yaml.size()) {
    const std::size_t end = std::min(yaml.find('\n', line), yaml.size());
    const std::size_t first = yaml.find_first_not_of(' ', line);
    if (first < end && yaml.compare(first, key.size() + 1, key + ":") == 0) {
      yaml.replace(first, end - first, key + ": " + value);
      return yaml;
    }
    line = end + 1;
  }
  throw std::runtime_error("mock_liver.yaml: no key " + key);
}

/// A cell config, shm names and DDS prefix unique to this test and process.
struct TestCell {
  fs::path dir;
  std::string name;
  fs::path config;
  std::string prefix;

  /// `overrides`: (key, value) replacing the development cell's, after the
  /// test settings below.
  explicit TestCell(double rate_hz, const std::vector<std::pair<std::string, std::string>>& overrides = {}) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    name = "e2e" + std::to_string(::getpid()) + "_" + info->name();
    prefix = "t_" + name;
    std::string tmpl = (fs::temp_directory_path() / "softgrasp-e2e-XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp");
    dir = tmpl;
    std::string y = file_text(kSource + "/config/cells/mock_liver.yaml");
    y = replace_line(y, "name", name);
    y = replace_line(y, "scene", kSource + "/config/scenes/liver.yaml");
    y = replace_line(y, "loop_rate_hz", std::to_string(rate_hz));
    y = replace_line(y, "config_file", kSource + "/config/dds/loopback.xml");
    y = replace_line(y, "topic_prefix", prefix);
    y = replace_line(y, "stats_period_s", "0.5");
    y = replace_line(y, "convergence_tolerance_m", "0.002");
    y = replace_line(y, "stall_window_s", "6.0");
    y = replace_line(y, "approach_speed_m_s", "0.03");
    y = replace_line(y, "mlockall", "false");
    // The timeouts are the shipped development cell's (0.3 s: it runs where
    // these tests run, loaded 2-core VMs included); the stale-observation
    // test stops the camera for far longer than that.
    for (const auto& [key, value] : overrides) y = replace_line(y, key, value);
    config = dir / "cell.yaml";
    std::ofstream(config) << y;
  }
  ~TestCell() {
    // The daemon's command ring outlives it by design (a segment left behind
    // shows readers a closed producer); the peer unlinks its own segments.
    (void)ipc::unlink_segment(ipc::segment_name(name, "gripper_command"));
    // Nothing else of this cell may be left in /dev/shm (the processes have
    // exited: Processes is declared after the cell); remove what is, so one
    // failure does not leave files behind for the next run.
    const std::string left = "softgrasp." + name + ".";
    std::error_code ec;
    for (const auto& e : fs::directory_iterator("/dev/shm", ec)) {
      const std::string file = e.path().filename().string();
      if (file.rfind(left, 0) != 0) continue;
      ADD_FAILURE() << "left in /dev/shm: " << file;
      fs::remove(e.path(), ec);
    }
    fs::remove_all(dir, ec);
  }
  /// The daemon's stderr (its log), written by start().
  [[nodiscard]] fs::path log() const { return dir / "softgraspd.log"; }
  [[nodiscard]] std::string log_text() const { return file_text(log()); }
};

/// The operator side: goal/command writers, state/plan/reply readers.
struct Operator {
  dds::Participant participant;
  dds::Writer<dds::GoalTopic> goals;
  dds::Writer<dds::CommandTopic> commands;
  dds::Reader<dds::CommandReplyTopic> replies;
  dds::Reader<dds::GraspPlanTopic> plans;
  dds::Reader<dds::TissueStateTopic> states;
  dds::Reader<dds::ModeTransitionTopic> transitions;
  dds::Reader<dds::LoopStatisticsTopic> stats;
  dds::Reader<dds::HealthTopic> health;
  std::vector<messages::ModeTransition> seen_transitions;
  messages::TissueState last_state;
  bool have_state = false;

  explicit Operator(const std::string& prefix)
      : participant(dds::ParticipantSettings{kSource + "/config/dds/loopback.xml", 0}),
        goals(participant, prefix),
        commands(participant, prefix),
        replies(participant, prefix),
        plans(participant, prefix),
        states(participant, prefix),
        transitions(participant, prefix),
        stats(participant, prefix),
        health(participant, prefix) {}

  /// Drains transitions and states (keeps the last state).
  void pump() {
    messages::ModeTransition t;
    while (transitions.take(t) == dds::TakeResult::kSample) {
      std::fprintf(stderr, "[transition] %d -> %d: %s\n", static_cast<int>(t.from), static_cast<int>(t.to),
                   text(t.reason).c_str());
      seen_transitions.push_back(t);
    }
    auto s = std::make_unique<messages::TissueState>();
    while (states.take(*s) == dds::TakeResult::kSample) {
      last_state = *s;
      have_state = true;
    }
  }
  /// Waits for the reply to `id`; nullopt on timeout.
  std::optional<messages::CommandReply> reply_to(std::uint64_t id, std::chrono::milliseconds timeout) {
    const auto until = Clock::now() + timeout;
    messages::CommandReply r;
    while (Clock::now() < until) {
      while (replies.take(r) == dds::TakeResult::kSample) {
        std::fprintf(stderr, "[reply] %llu %s: %s\n", static_cast<unsigned long long>(r.request_id),
                     r.accepted ? "accepted" : "rejected", text(r.reason).c_str());
        if (r.request_id == id) return r;
      }
      pump();
      (void)replies.wait(20ms);
    }
    return std::nullopt;
  }
  bool wait_until(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
    const auto until = Clock::now() + timeout;
    while (Clock::now() < until) {
      pump();
      if (done()) return true;
      std::this_thread::sleep_for(10ms);
    }
    pump();
    return done();
  }
  bool mode_is(messages::Mode m) const { return have_state && last_state.mode == m; }
  void command(std::uint64_t id, messages::CommandKind kind) {
    messages::Command c;
    c.request_id = id;
    c.kind = kind;
    ASSERT_EQ(commands.write(c), DDS_RETCODE_OK);
  }
};

messages::Goal liver_goal(std::uint64_t id) {
  auto g = messages::Goal{};
  g.request_id = id;
  g.arm_count = 1;
  const std::vector<cloud::KeyPoint> kps = cloud::read_key_points(kKeyPoints);
  g.key_point_count = static_cast<std::uint32_t>(kps.size());
  for (std::size_t i = 0; i < kps.size(); ++i) {
    g.key_point_current_m[i] = {kps[i].current.x(), kps[i].current.y(), kps[i].current.z()};
    g.key_point_target_m[i] = {kps[i].target.x(), kps[i].target.y(), kps[i].target.z()};
  }
  return g;
}

/// The shipped lifted-liver cloud as `softgrasp goal --target-cloud` sends
/// it: thinned by a fixed stride to the topic's bound (6,000 → 3,000 points).
std::unique_ptr<messages::Goal> liver_cloud_goal(std::uint64_t id) {
  auto g = std::make_unique<messages::Goal>();
  g->request_id = id;
  g->arm_count = 1;
  (void)messages::fill_goal_cloud(cloud::read_point_cloud(kCloud).points, *g);
  return g;
}

struct Processes {
  std::unique_ptr<ChildProcess> daemon;
  /// The peer playing both sides, or only the camera when `arm` is set.
  std::unique_ptr<ChildProcess> peer;
  /// The arm peer when the two sides are separate processes.
  std::unique_ptr<ChildProcess> arm;
  ~Processes() {
    if (arm) arm->terminate();
    if (peer) peer->terminate();
    if (daemon) daemon->terminate();
    if (daemon) (void)daemon->wait_exit(10s);
    if (peer) (void)peer->wait_exit(5s);
    if (arm) (void)arm->wait_exit(5s);
  }
};

/// Waits for `child` to exit (its code, or -1 if killed) and forgets it,
/// so that ~Processes does not wait for it again: ChildProcess::wait_exit
/// on a child already reaped waits out its whole timeout.
int reap(std::unique_ptr<ChildProcess>& child, std::chrono::milliseconds timeout) {
  const int code = child->wait_exit(timeout);
  child.reset();
  return code;
}

/// What the peer's camera reports: the key-point CSV's feature nodes, or
/// (for a point-cloud goal) the scene's feature nodes.
enum class Observed { kCsvFeatures, kSceneFeatures };

void start_daemon(Processes& p, const TestCell& cell) {
  p.daemon = std::make_unique<ChildProcess>(
      std::vector<std::string>{SOFTGRASPD_PATH, "--config", cell.config.string()}, cell.log().string());
  ASSERT_TRUE(p.daemon->started());
}

/// cell_sim_peer in `role` (both, camera or arm) for `cell`, then `extra`.
std::unique_ptr<ChildProcess> start_peer(const TestCell& cell, const std::string& role, Observed observed,
                                         const std::vector<std::string>& extra,
                                         const std::string& stderr_file = {}) {
  std::vector<std::string> argv{
      CELL_SIM_PEER_PATH, "--cell", cell.name, "--scene", kSource + "/config/scenes/liver.yaml",
      "--duration",       "110",    "--role",  role};
  if (role != "arm") {
    if (observed == Observed::kCsvFeatures) {
      argv.insert(argv.end(), {"--keypoints", kKeyPoints});
    } else {
      argv.emplace_back("--scene-features");
    }
  }
  argv.insert(argv.end(), extra.begin(), extra.end());
  auto peer = std::make_unique<ChildProcess>(argv, stderr_file);
  EXPECT_TRUE(peer->started()) << role;
  return peer;
}

/// softgraspd and one peer playing camera and arm.
void start(Processes& p, const TestCell& cell, const std::vector<std::string>& peer_extra,
           Observed observed = Observed::kCsvFeatures) {
  ASSERT_NO_FATAL_FAILURE(start_daemon(p, cell));
  p.peer = start_peer(cell, "both", observed, peer_extra);
}

/// softgraspd and two peers, `--role arm` and `--role camera`, as with a
/// real arm driver beside the camera; the camera's log goes to
/// `camera_log` if given.
void start_split(Processes& p, const TestCell& cell, const std::string& camera_log = {}) {
  ASSERT_NO_FATAL_FAILURE(start_daemon(p, cell));
  p.arm = start_peer(cell, "arm", Observed::kCsvFeatures, {});
  p.peer = start_peer(cell, "camera", Observed::kCsvFeatures, {}, camera_log);
}

/// Sends `goal` (default: the key-point goal, request id 1), then `plan` (id 2).
std::shared_ptr<messages::GraspPlan> goal_and_plan(Operator& op, const messages::Goal* goal = nullptr,
                                                   std::string* goal_reason = nullptr) {
  const std::unique_ptr<messages::Goal> key_point_goal =
      goal == nullptr ? std::make_unique<messages::Goal>(liver_goal(1)) : nullptr;
  if (goal == nullptr) goal = key_point_goal.get();
  EXPECT_TRUE(op.goals.wait_for_readers(1, 30s)) << "softgraspd's goal reader never matched";
  EXPECT_TRUE(op.commands.wait_for_readers(1, 30s));
  // goal is reliable + volatile: a sample written before the daemon's reader
  // has matched this writer (discovery is not symmetric in time) is lost, so
  // give discovery a moment and resend if no reply comes.
  std::this_thread::sleep_for(500ms);
  std::optional<messages::CommandReply> goal_reply;
  for (int attempt = 0; attempt < 3 && !goal_reply; ++attempt) {
    EXPECT_EQ(op.goals.write(*goal), DDS_RETCODE_OK);
    goal_reply = op.reply_to(goal->request_id, 10s);
  }
  EXPECT_TRUE(goal_reply && goal_reply->accepted)
      << "goal not accepted" << (goal_reply ? ": " + text(goal_reply->reason) : std::string());
  if (goal_reply && goal_reason != nullptr) *goal_reason = text(goal_reply->reason);
  if (!goal_reply || !goal_reply->accepted) return nullptr;
  op.command(2, messages::CommandKind::kPlan);
  const auto plan_reply = op.reply_to(2, 20s);
  EXPECT_TRUE(plan_reply && plan_reply->accepted)
      << (plan_reply ? text(plan_reply->reason) : "no reply to plan");
  auto plan = std::make_shared<messages::GraspPlan>();
  EXPECT_EQ(op.plans.take_within(*plan, 60s), dds::TakeResult::kSample) << "no GraspPlan";
  EXPECT_EQ(plan->request_id, 2u);
  EXPECT_EQ(plan->arm_count, 1u);
  EXPECT_GT(plan->ranking_count, 0u);
  EXPECT_TRUE(op.wait_until([&] { return op.mode_is(messages::Mode::kPlanned); }, 30s)) << "never planned";
  return plan;
}

bool reached_manipulating(Operator& op, Processes& p) {
  op.command(3, messages::CommandKind::kStart);
  const auto r = op.reply_to(3, 10s);
  EXPECT_TRUE(r && r->accepted) << (r ? text(r->reason) : "no reply to start");
  const bool ok = op.wait_until(
      [&] { return op.mode_is(messages::Mode::kManipulating) || op.mode_is(messages::Mode::kFault); }, 40s);
  EXPECT_TRUE(ok && op.mode_is(messages::Mode::kManipulating))
      << "mode " << static_cast<int>(op.last_state.mode) << "\npeer:\n"
      << p.peer->output();
  return ok && op.mode_is(messages::Mode::kManipulating);
}

/// From manipulating to the end of the task: the first measured e_f, then
/// converged (e_f within the 2 mm tolerance) or, if the loop stalled or ran
/// out of `timeout`, at least half the initial e_f; never a fault.
void expect_error_falls_to_the_end(Operator& op, const char* label, std::chrono::seconds timeout) {
  double initial = -1.0;
  ASSERT_TRUE(op.wait_until(
      [&] {
        if (op.last_state.feature_error_m > 0.0) initial = op.last_state.feature_error_m;
        return initial > 0.0;
      },
      10s));
  const bool ended = op.wait_until(
      [&] {
        return op.mode_is(messages::Mode::kConverged) || op.mode_is(messages::Mode::kStalled) ||
               op.mode_is(messages::Mode::kFault);
      },
      timeout);
  const double final_error = op.last_state.feature_error_m;
  std::fprintf(stderr, "[%s] e_f %.3g m -> %.3g m, mode %d, ended %d\n", label, initial, final_error,
               static_cast<int>(op.last_state.mode), ended);
  EXPECT_NE(op.last_state.mode, messages::Mode::kFault);
  if (op.last_state.mode == messages::Mode::kConverged) {
    EXPECT_LE(final_error, 0.002);
  } else {
    // Not converged within the bound: the loop must at least have halved e_f.
    EXPECT_LT(final_error, 0.5 * initial) << "e_f did not decrease by 2x";
  }
}

bool has_transition(const Operator& op, messages::Mode from, messages::Mode to, const std::string& needle) {
  for (const auto& t : op.seen_transitions) {
    if (t.from == from && t.to == to && text(t.reason).find(needle) != std::string::npos) return true;
  }
  return false;
}

/// The key-point goal from idle to the end of the task, then SIGTERM to
/// the daemon: plan, manipulating, e_f falls (expect_error_falls_to_the_end),
/// loop statistics and every component healthy on the way.
void goal_plan_manipulate_converges(Operator& op, Processes& p) {
  const auto plan = goal_and_plan(op);
  ASSERT_NE(plan, nullptr);
  EXPECT_EQ(op.last_state.grasp_nodes[0], plan->chosen_nodes[0]) << "planned: the plan's grasp";
  ASSERT_TRUE(reached_manipulating(op, p));
  ASSERT_NO_FATAL_FAILURE(expect_error_falls_to_the_end(op, "e2e", 50s));
  // Loop statistics arrive (every stats_period_s).
  messages::LoopStatistics stats;
  EXPECT_EQ(op.stats.take_within(stats, 5s), dds::TakeResult::kSample);
  EXPECT_GT(stats.steps, 0u);
  // Health of the daemon, the camera and the arm (every stats_period_s).
  std::set<std::string> healthy;
  messages::Health h;
  const auto health_until = std::chrono::steady_clock::now() + 5s;
  while (healthy.size() < 3 && std::chrono::steady_clock::now() < health_until) {
    if (op.health.take_within(h, 1s) != dds::TakeResult::kSample) continue;
    if (h.state == messages::HealthState::kOk) healthy.insert(std::string(h.component.chars.data()));
  }
  EXPECT_TRUE(healthy.contains("softgraspd") && healthy.contains("camera") && healthy.contains("arm0"))
      << "healthy components seen: " << healthy.size();
  p.daemon->terminate();
  EXPECT_EQ(reap(p.daemon, 15s), 0);
}

TEST(CellE2E, GoalPlanManipulateConverges) {
  TestCell cell(200.0);
  Operator op(cell.prefix);
  Processes p;
  start(p, cell, {});
  ASSERT_NO_FATAL_FAILURE(goal_plan_manipulate_converges(op, p));
}

// The same task with the camera and the arm as two processes (as beside a
// real arm driver): the camera learns the grasp and the gripper's motion
// from the ArmState channel alone, read beside the daemon.
TEST(CellE2E, SplitPeersGoalPlanManipulateConverges) {
  TestCell cell(200.0);
  Operator op(cell.prefix);
  Processes p;
  start_split(p, cell);
  ASSERT_NO_FATAL_FAILURE(goal_plan_manipulate_converges(op, p));
  p.peer->terminate();
  EXPECT_EQ(reap(p.peer, 5s), 0) << "camera peer";
  p.arm->terminate();
  EXPECT_EQ(reap(p.arm, 5s), 0) << "arm peer";
}

/// softgrasp-arm on the mock backend (simulated CiA 402 drives on its
/// virtual CAN bus) for `cell`: the shipped mock arm with the cell's name,
/// and a command timeout for loaded CI machines.
std::unique_ptr<ChildProcess> start_arm_driver(const TestCell& cell, const std::string& log) {
  std::string y = replace_line(file_text(kSource + "/config/arms/mock_arm.yaml"), "cell", cell.name);
  y = replace_line(y, "command_timeout_s", "0.5");
  const fs::path config = cell.dir / "arm.yaml";
  std::ofstream(config) << y;
  auto arm = std::make_unique<ChildProcess>(
      std::vector<std::string>{SOFTGRASP_ARM_PATH, "--config", config.string()}, log);
  EXPECT_TRUE(arm->started());
  return arm;
}

/// The arm driver's ArmState, read beside the daemon.
ipc::ArmState read_arm_state(const TestCell& cell) {
  ipc::LatestValueReader<ipc::ArmState> reader(ipc::ReaderOptions(ipc::segment_name(cell.name, "arm_state")));
  (void)reader.read();
  return reader.value();
}

// The task with the real arm driver: softgrasp-arm boots its simulated
// drives over CANopen, and the daemon's commands become RPDOs, SYNCs and
// joint motion through IK; the camera peer learns the gripper from the
// driver's ArmState.
TEST(CellE2E, ArmDriverGoalPlanManipulateConverges) {
  TestCell cell(200.0);
  Operator op(cell.prefix);
  Processes p;
  ASSERT_NO_FATAL_FAILURE(start_daemon(p, cell));
  p.arm = start_arm_driver(cell, (cell.dir / "arm.log").string());
  p.peer = start_peer(cell, "camera", Observed::kCsvFeatures, {});
  goal_plan_manipulate_converges(op, p);
  if (HasFailure()) {
    ADD_FAILURE() << "arm driver log:\n" << file_text(cell.dir / "arm.log");
    return;
  }
  p.peer->terminate();
  EXPECT_EQ(reap(p.peer, 5s), 0) << "camera peer";
  p.arm->terminate();
  EXPECT_EQ(reap(p.arm, 5s), 0) << "arm driver";
  const std::string log = file_text(cell.dir / "arm.log");
  EXPECT_THAT(log, ::testing::HasSubstr("drives disabled")) << log;
}

// The daemon dies mid-task: the arm driver quick-stops on its command
// timeout; the arm does not keep moving on a dead daemon.
TEST(CellE2E, ArmDriverQuickStopsWhenTheDaemonDies) {
  TestCell cell(200.0);
  Operator op(cell.prefix);
  Processes p;
  ASSERT_NO_FATAL_FAILURE(start_daemon(p, cell));
  p.arm = start_arm_driver(cell, (cell.dir / "arm.log").string());
  p.peer = start_peer(cell, "camera", Observed::kCsvFeatures, {});
  ASSERT_NE(goal_and_plan(op), nullptr);
  ASSERT_TRUE(reached_manipulating(op, p));
  // Following the daemon's commands: moving, or holding while the daemon
  // holds (under a sanitizer's slowdown its compliance snapshots age).
  const ipc::DriverState following = read_arm_state(cell).driver_state;
  ASSERT_TRUE(following == ipc::DriverState::kMoving || following == ipc::DriverState::kHolding)
      << static_cast<int>(following);
  ASSERT_EQ(::kill(p.daemon->pid(), SIGKILL), 0);
  EXPECT_EQ(reap(p.daemon, 5s), -1);
  const auto killed = Clock::now();
  ipc::ArmState s;
  while (Clock::now() - killed < 5s) {
    s = read_arm_state(cell);
    if (s.driver_state == ipc::DriverState::kQuickStopped) break;
    std::this_thread::sleep_for(5ms);
  }
  const double after_s = std::chrono::duration<double>(Clock::now() - killed).count();
  ASSERT_EQ(s.driver_state, ipc::DriverState::kQuickStopped);
  EXPECT_EQ(s.fault_bits & ipc::ArmFault::kCommandTimeout, ipc::ArmFault::kCommandTimeout);
  // The command timeout (0.5 s) plus the polling; a loaded machine may add a little.
  EXPECT_LT(after_s, 1.5);
  // Stopped: the gripper stays where the quick stop left it.
  std::this_thread::sleep_for(300ms);
  const ipc::ArmState a = read_arm_state(cell);
  std::this_thread::sleep_for(300ms);
  const ipc::ArmState b = read_arm_state(cell);
  EXPECT_NEAR(a.gripper_position_m.x, b.gripper_position_m.x, 1e-6);
  EXPECT_NEAR(a.gripper_position_m.y, b.gripper_position_m.y, 1e-6);
  EXPECT_NEAR(a.gripper_position_m.z, b.gripper_position_m.z, 1e-6);
}

// A point-cloud goal (the shipped lifted-liver cloud, thinned as the CLI
// sends it): the daemon registers the model onto it and plans on the
// scene's 75 features, which the peer's camera reports as key points.
TEST(CellE2E, CloudGoalPlanManipulateConverges) {
  TestCell cell(200.0);
  Operator op(cell.prefix);
  Processes p;
  start(p, cell, {}, Observed::kSceneFeatures);
  const auto goal = liver_cloud_goal(1);
  ASSERT_EQ(goal->key_point_count, 0u);
  ASSERT_EQ(goal->cloud_count, 3000u);
  std::string accepted;
  const auto plan = goal_and_plan(op, goal.get(), &accepted);
  ASSERT_NE(plan, nullptr);
  EXPECT_NE(accepted.find("goal accepted: 75 features"), std::string::npos) << accepted;
  // The cloud was made by lifting node tag 284 (config/targets/README.md).
  EXPECT_EQ(plan->chosen_nodes[0], 284u);
  ASSERT_TRUE(reached_manipulating(op, p));
  ASSERT_TRUE(op.wait_until([&] { return op.last_state.feature_count > 0; }, 10s));
  EXPECT_EQ(op.last_state.feature_count, 75u);
  ASSERT_NO_FATAL_FAILURE(expect_error_falls_to_the_end(op, "e2e cloud", 40s));
  p.daemon->terminate();
  EXPECT_EQ(reap(p.daemon, 15s), 0);
}

// The camera stops 1 s into manipulating: the loop holds (an event, not a
// fault) and stays manipulating. Robust to a loaded machine, where this
// test once failed: the subject is the observation, so what a whole-machine
// stall of the drivers would otherwise fault is put out of its reach (the
// arm-state limit raised to 5 s; a 100 Hz loop, so the 64-command ring
// holds 0.64 s), and the check is over every state and transition of a
// window that includes such a stall (the peer stopped for 0.45 s), not one
// sample at a fixed delay.
TEST(CellE2E, StaleObservationHolds) {
  TestCell cell(100.0, {{"arm_state_timeout_s", "5.0"}});
  Operator op(cell.prefix);
  Processes p;
  start(p, cell, {"--stale-after-grasp", "1.0"});
  ASSERT_NE(goal_and_plan(op), nullptr);
  ASSERT_TRUE(reached_manipulating(op, p));
  ASSERT_TRUE(op.wait_until(
      [&] {
        return has_transition(op, messages::Mode::kManipulating, messages::Mode::kManipulating,
                              "observation stale");
      },
      30s))
      << "no hold event for the stale observation";
  // The camera stays stopped: for the next 1.5 s every state is
  // manipulating (holding), and nothing leaves that mode, through a 0.45 s
  // stall of the drivers as a loaded VM has them (the peer stopped).
  const std::size_t seen = op.seen_transitions.size();
  const auto until = std::chrono::steady_clock::now() + 1500ms;
  ASSERT_EQ(::kill(p.peer->pid(), SIGSTOP), 0);
  std::this_thread::sleep_for(450ms);
  ASSERT_EQ(::kill(p.peer->pid(), SIGCONT), 0);
  int states = 0;
  while (std::chrono::steady_clock::now() < until) {
    const std::int64_t stamp = op.last_state.time_ns;
    op.pump();
    if (op.last_state.time_ns != stamp) {
      ++states;
      EXPECT_EQ(op.last_state.mode, messages::Mode::kManipulating)
          << "a stale observation holds, it does not fault";
    }
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_GT(states, 0) << "no state in a second";
  for (std::size_t i = seen; i < op.seen_transitions.size(); ++i) {
    const auto& t = op.seen_transitions[i];
    EXPECT_EQ(t.to, messages::Mode::kManipulating) << "left manipulating: " << text(t.reason);
  }
  EXPECT_FALSE(has_transition(op, messages::Mode::kManipulating, messages::Mode::kFault, ""))
      << "a stale observation never faults";
  p.daemon->terminate();
  EXPECT_EQ(reap(p.daemon, 15s), 0);
}

TEST(CellE2E, ArmFaultFaults) {
  TestCell cell(200.0);
  Operator op(cell.prefix);
  Processes p;
  start(p, cell, {"--fault-after-grasp", "1.0"});
  ASSERT_NE(goal_and_plan(op), nullptr);
  ASSERT_TRUE(reached_manipulating(op, p));
  EXPECT_TRUE(op.wait_until([&] { return op.mode_is(messages::Mode::kFault); }, 20s));
  EXPECT_TRUE(has_transition(op, messages::Mode::kManipulating, messages::Mode::kFault, "fault"));
  p.daemon->terminate();
  EXPECT_EQ(reap(p.daemon, 15s), 0);
}

// The arm process dies (SIGKILL) while manipulating, the camera process
// lives on. The daemon does what it does for any arm state that stops
// coming: after arm_state_timeout_s (0.3 s) the state is stale (or too
// old) and an engaged cell faults and holds. The camera, its gripper now
// unknown, says so once and keeps publishing the last world: fresh frames,
// the grasped tissue as it was, not released to rest.
TEST(CellE2E, CameraHoldsTheWorldWhenTheArmIsGone) {
  TestCell cell(200.0);
  Operator op(cell.prefix);
  Processes p;
  const fs::path camera_log = cell.dir / "camera.log";
  const auto camera_said = [&] {
    std::ifstream in(camera_log);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  start_split(p, cell, camera_log.string());
  ASSERT_NE(goal_and_plan(op), nullptr);
  ASSERT_TRUE(reached_manipulating(op, p));
  std::this_thread::sleep_for(1s);  // the tissue is moved away from rest
  ASSERT_NE(camera_said().find("camera: grasp seen at node"), std::string::npos) << camera_said();

  ASSERT_EQ(::kill(p.arm->pid(), SIGKILL), 0);
  EXPECT_EQ(reap(p.arm, 5s), -1);
  EXPECT_TRUE(op.wait_until([&] { return op.mode_is(messages::Mode::kFault); }, 10s))
      << "mode " << static_cast<int>(op.last_state.mode);
  // From manipulating, or converged if a loaded machine got there first
  // (engaged too).
  EXPECT_TRUE(has_transition(op, messages::Mode::kManipulating, messages::Mode::kFault, "arm 0 state") ||
              has_transition(op, messages::Mode::kConverged, messages::Mode::kFault, "arm 0 state"))
      << "a missing arm state faults (arm_state_timeout_s)";
  const std::string unknown = "gripper unknown, keeping the last world";
  const auto until = Clock::now() + 5s;
  while (camera_said().find(unknown) == std::string::npos && Clock::now() < until) {
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_NE(camera_said().find(unknown), std::string::npos) << camera_said();

  // The observation keeps coming, and it is the held world: the same
  // positions every frame, away from where the key points rest.
  ipc::ReaderOptions ro(ipc::segment_name(cell.name, "keypoints"));
  ro.stale_after_ns = 300'000'000;
  ipc::LatestValueReader<ipc::KeyPointObservation> observed(ro);
  ASSERT_TRUE(op.wait_until([&] { return observed.read().status == ipc::Status::kFresh; }, 2s));
  const ipc::KeyPointObservation held = observed.value();
  const messages::Goal goal = liver_goal(1);
  ASSERT_EQ(held.count, goal.key_point_count);
  double moved = 0.0;
  for (std::uint32_t i = 0; i < held.count; ++i) {
    const auto& a = held.key_points[i].position_m;
    const auto& r = goal.key_point_current_m[i];
    moved = std::max(moved, std::hypot(a.x - r.x, a.y - r.y, a.z - r.z));
  }
  EXPECT_GT(moved, 1e-3) << "the held world is the grasped one, not the tissue at rest";
  int frames = 0;
  std::uint64_t last_frame = held.frame_id;
  const auto watch_until = Clock::now() + 1s;
  while (Clock::now() < watch_until) {
    const ipc::ReadInfo info = observed.read_if_new();
    EXPECT_NE(info.status, ipc::Status::kStale) << "the camera stopped";
    if (info.updated && observed.value().frame_id != last_frame) {
      ++frames;
      last_frame = observed.value().frame_id;
      for (std::uint32_t i = 0; i < held.count; ++i) {
        const auto& a = observed.value().key_points[i].position_m;
        const auto& b = held.key_points[i].position_m;
        EXPECT_LT(std::hypot(a.x - b.x, a.y - b.y, a.z - b.z), 1e-9) << "key point " << i << " moved";
      }
    }
    std::this_thread::sleep_for(10ms);
  }
  std::fprintf(stderr, "[held] %d frames in 1 s, key points up to %.2f mm from rest\n", frames, 1e3 * moved);
  EXPECT_GE(frames, 10) << "frames in 1 s of a 30 Hz camera";
  const std::string log = camera_said();
  EXPECT_EQ(log.find(unknown), log.rfind(unknown)) << "told once:\n" << log;
  EXPECT_EQ(log.find("released"), std::string::npos) << log;

  // A killed producer leaves its segment behind (readers see it stale).
  EXPECT_TRUE(ipc::unlink_segment(ipc::segment_name(cell.name, "arm_state")));
  p.daemon->terminate();
  EXPECT_EQ(reap(p.daemon, 15s), 0);
  p.peer->terminate();
  EXPECT_EQ(reap(p.peer, 5s), 0) << "camera peer";
}

TEST(CellE2E, BadGoalIsRejected) {
  TestCell cell(100.0);
  Operator op(cell.prefix);
  Processes p;
  start(p, cell, {});
  ASSERT_TRUE(op.goals.wait_for_readers(1, 30s));
  ASSERT_TRUE(op.commands.wait_for_readers(1, 30s));
  std::this_thread::sleep_for(500ms);  // see goal_and_plan
  messages::Goal empty;
  empty.request_id = 7;
  std::optional<messages::CommandReply> r;
  for (int attempt = 0; attempt < 3 && !r; ++attempt) {
    ASSERT_EQ(op.goals.write(empty), DDS_RETCODE_OK);
    r = op.reply_to(7, 8s);
  }
  ASSERT_TRUE(r.has_value());
  EXPECT_FALSE(r->accepted);
  EXPECT_NE(text(r->reason).find("no key points"), std::string::npos) << text(r->reason);

  messages::Goal far = liver_goal(8);
  far.key_point_current_m[0] = {1.0, 1.0, 1.0};  // a metre off the organ
  ASSERT_EQ(op.goals.write(far), DDS_RETCODE_OK);
  const auto r2 = op.reply_to(8, 20s);
  ASSERT_TRUE(r2.has_value());
  EXPECT_FALSE(r2->accepted) << text(r2->reason);
  // Planning without an accepted goal is refused by the loop.
  op.command(9, messages::CommandKind::kPlan);
  const auto r3 = op.reply_to(9, 10s);
  ASSERT_TRUE(r3.has_value());
  EXPECT_FALSE(r3->accepted);
  p.daemon->terminate();
  EXPECT_EQ(reap(p.daemon, 15s), 0);
}

// Every goal is answered at once, whatever the mode, and nothing is
// applied later that the operator was not told about: a goal sent while
// manipulating or in fault is rejected with the mode and what to do (it
// used to wait unanswered and be applied after the next reset, which drops
// goals). The journal tells the story: each transition with its reason,
// each reply.
TEST(CellE2E, GoalsInEveryModeAreAnsweredAtOnce) {
  TestCell cell(200.0);
  Operator op(cell.prefix);
  Processes p;
  start(p, cell, {});
  ASSERT_NE(goal_and_plan(op), nullptr);
  ASSERT_TRUE(reached_manipulating(op, p));
  const auto send_goal = [&](std::uint64_t id) {
    const messages::Goal g = liver_goal(id);
    EXPECT_EQ(op.goals.write(g), DDS_RETCODE_OK);
    return op.reply_to(id, 10s);
  };
  const auto engaged = send_goal(50);
  ASSERT_TRUE(engaged.has_value()) << "no reply to a goal while manipulating";
  EXPECT_FALSE(engaged->accepted);
  EXPECT_EQ(text(engaged->reason),
            "goal rejected: the cell is manipulating, the gripper engaged (send stop first)");

  op.command(51, messages::CommandKind::kAbort);
  const auto aborted = op.reply_to(51, 10s);
  ASSERT_TRUE(aborted && aborted->accepted);
  ASSERT_TRUE(op.wait_until([&] { return op.mode_is(messages::Mode::kFault); }, 10s));
  const auto in_fault = send_goal(52);
  ASSERT_TRUE(in_fault.has_value()) << "no reply to a goal in fault";
  EXPECT_FALSE(in_fault->accepted);
  EXPECT_EQ(text(in_fault->reason), "goal rejected: the cell is in fault (send reset first)");

  op.command(53, messages::CommandKind::kReset);
  const auto reset = op.reply_to(53, 10s);
  ASSERT_TRUE(reset && reset->accepted);
  ASSERT_TRUE(op.wait_until([&] { return op.mode_is(messages::Mode::kIdle); }, 10s));
  // Neither rejected goal came into force after the reset: no goal, so no plan.
  std::this_thread::sleep_for(500ms);
  op.command(54, messages::CommandKind::kPlan);
  const auto plan = op.reply_to(54, 10s);
  ASSERT_TRUE(plan.has_value());
  EXPECT_FALSE(plan->accepted) << text(plan->reason);
  EXPECT_EQ(text(plan->reason), "plan: no goal (send a goal first)");
  op.pump();
  EXPECT_EQ(op.last_state.grasp_nodes[0], messages::kNoGraspNode) << "idle after reset shows no grasp";

  // Two goals written back to back: both answered (the first used to get
  // nothing), the second in force.
  ASSERT_EQ(op.goals.write(liver_goal(60)), DDS_RETCODE_OK);
  ASSERT_EQ(op.goals.write(liver_goal(61)), DDS_RETCODE_OK);
  std::map<std::uint64_t, messages::CommandReply> answers;
  const auto until = std::chrono::steady_clock::now() + 30s;
  while (answers.size() < 2 && std::chrono::steady_clock::now() < until) {
    messages::CommandReply r;
    while (op.replies.take(r) == dds::TakeResult::kSample) {
      if (r.request_id == 60 || r.request_id == 61) answers[r.request_id] = r;
    }
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_EQ(answers.count(60), 1u) << "the first of two goals back to back was never answered";
  ASSERT_EQ(answers.count(61), 1u) << "the second of two goals back to back was never answered";
  if (!answers[60].accepted) {
    EXPECT_EQ(text(answers[60].reason), "goal rejected: superseded by goal 61 before it was in force");
  }
  EXPECT_TRUE(answers[61].accepted) << text(answers[61].reason);

  p.daemon->terminate();
  EXPECT_EQ(reap(p.daemon, 15s), 0);
  const std::string log = cell.log_text();
  EXPECT_NE(log.find("mode idle -> planned: "), std::string::npos) << log;
  EXPECT_NE(log.find("mode planned -> approaching: operator start (request 3)"), std::string::npos) << log;
  EXPECT_NE(log.find("mode approaching -> manipulating: "), std::string::npos) << log;
  EXPECT_NE(log.find("mode manipulating -> fault: operator abort (request 51)"), std::string::npos) << log;
  EXPECT_NE(log.find("mode fault -> idle: operator reset (request 53)"), std::string::npos) << log;
  EXPECT_NE(log.find("reply to request 1: accepted: goal accepted: 8 features"), std::string::npos) << log;
  EXPECT_NE(log.find("reply to request 52: rejected: goal rejected: the cell is in fault"), std::string::npos)
      << log;
  EXPECT_NE(log.find("reply to request 61: accepted: goal accepted: 8 features"), std::string::npos) << log;
  // One goal, one "accepted" in the journal (not again when its plan came).
  const std::string told = "mode idle: goal 1 accepted (8 features)";
  const std::size_t first = log.find(told);
  EXPECT_NE(first, std::string::npos) << log;
  EXPECT_EQ(log.find(told, first + told.size()), std::string::npos) << "told twice:\n" << log;
}

}  // namespace
