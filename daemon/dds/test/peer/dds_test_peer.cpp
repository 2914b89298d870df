// The other process of the DDS multi-process tests.
//
//   dds_test_peer publish CONFIG PREFIX COUNT
//       publishes a GraspPlan and a Health (transient local), then COUNT
//       TissueStates (step 1..COUNT, 2 ms apart) once a state reader matched;
//       prints "ready" after the plan, "done" at the end.
//   dds_test_peer fake-daemon CONFIG PREFIX SECONDS [silent-goals]
//       a stand-in softgraspd endpoint on a DdsBridge: publishes state, loop
//       statistics, health, a mode transition and a plan (predicted e_f
//       6.2e-7 m^2); answers every command (accepted, except resume: "not
//       paused") and, as softgraspd does, every goal with a CommandReply of
//       its request id (rejected: a cloud of fewer than 10 points; accepted
//       otherwise); prints each goal and command received. silent-goals:
//       goals get no answer (a daemon that never replies). Ends after
//       SECONDS or on SIGTERM.
// Every wait is bounded; exit 0 on success, 1 on a timeout, 2 on usage.

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <thread>

#include "softgrasp/dds/bridge.hpp"
#include "softgrasp/dds/endpoint.hpp"
#include "softgrasp/dds/sample_text.hpp"

namespace {

using namespace softgrasp;
using namespace std::chrono_literals;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int /*signal*/) { g_stop = 1; }

using dds::set_text;

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

int run_publish(const std::string& config, const std::string& prefix, int count) {
  dds::Participant participant({config, 0});
  dds::Writer<dds::GraspPlanTopic> plan_writer(participant, prefix);
  dds::Writer<dds::HealthTopic> health_writer(participant, prefix);
  dds::Writer<dds::TissueStateTopic> state_writer(participant, prefix);

  messages::GraspPlan plan;
  plan.request_id = 42;
  set_text(plan.method, "exact");
  plan.arm_count = 1;
  plan.chosen_nodes[0] = 1234;
  plan.ranking_count = 3;
  for (std::uint32_t i = 0; i < 3; ++i) {
    plan.ranking[i].nodes[0] = 1234 + i;
    plan.ranking[i].predicted_error = 0.001 * (i + 1);
  }
  if (plan_writer.write(plan) != DDS_RETCODE_OK) return 1;
  messages::Health health;
  set_text(health.component, "peer");
  health.state = messages::HealthState::kWarning;
  health.fault_codes = 0x5;
  set_text(health.text, "from the peer");
  if (health_writer.write(health) != DDS_RETCODE_OK) return 1;
  std::printf("ready\n");
  std::fflush(stdout);

  if (!state_writer.wait_for_readers(1, 20s)) return 1;
  std::this_thread::sleep_for(100ms);  // let the reader's side finish matching too
  messages::TissueState state;
  state.feature_count = 2;
  for (int i = 1; i <= count && g_stop == 0; ++i) {
    state.step = static_cast<std::uint64_t>(i);
    state.time_ns = now_ns();
    state.feature_positions_m[1].z = 0.001 * i;
    if (state_writer.write(state) != DDS_RETCODE_OK) return 1;
    std::this_thread::sleep_for(2ms);
  }
  // Keep the plan/health writers (transient local) alive until the test
  // has taken what it needs; it terminates us.
  std::printf("done\n");
  std::fflush(stdout);
  const auto until = std::chrono::steady_clock::now() + 20s;
  while (g_stop == 0 && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(10ms);
  return 0;
}

// The fake daemon's answer to a goal (softgraspd's rule for small clouds).
messages::CommandReply goal_reply(const messages::Goal& goal) {
  messages::CommandReply reply;
  reply.request_id = goal.request_id;
  if (goal.key_point_count == 0 && goal.cloud_count < 10) {
    set_text(reply.reason,
             "goal rejected: " + std::to_string(goal.cloud_count) + " cloud points, at least 10 needed");
    return reply;
  }
  reply.accepted = true;
  const std::uint32_t features = goal.key_point_count > 0 ? goal.key_point_count : 75;
  // As softgraspd, the method the plan will run: none takes the cell's
  // default and auto is resolved, both exact for the shipped cell.
  std::string method(goal.method.chars.data());
  if (method.empty() || method == "auto" || method == "automatic") method = "exact";
  set_text(reply.reason, "goal accepted: " + std::to_string(features) + " features, method " + method);
  return reply;
}

int run_fake_daemon(const std::string& config, const std::string& prefix, double seconds, bool answer_goals) {
  dds::Participant participant({config, 0});
  auto channels = std::make_unique<dds::BridgeChannels>();
  dds::BridgeSettings settings;
  settings.topic_prefix = prefix;
  dds::DdsBridge bridge(participant, *channels, settings);
  bridge.start();

  messages::Health health;
  health.time_ns = now_ns();
  set_text(health.component, "softgraspd");
  set_text(health.text, "fake daemon");
  (void)channels->health.try_push(health);
  messages::ModeTransition transition;
  transition.time_ns = now_ns();
  transition.from = messages::Mode::kIdle;
  transition.to = messages::Mode::kPlanned;
  set_text(transition.reason, "fake plan ready");
  (void)channels->transitions.try_push(transition);
  auto plan = std::make_unique<messages::GraspPlan>();
  plan->time_ns = now_ns();
  plan->request_id = 7;
  set_text(plan->method, "exact");
  plan->arm_count = 1;
  plan->chosen_nodes[0] = 77;
  plan->ranking_count = 1;
  plan->ranking[0].nodes[0] = 77;
  plan->ranking[0].predicted_error = 6.2e-7;  // m^2, summed over the features
  plan->total_ms = 2.5;
  (void)channels->plans.try_push(*plan, plan->time_ns);
  channels->wakeup.notify();
  std::printf("ready\n");
  std::fflush(stdout);

  auto state = std::make_unique<messages::TissueState>();
  state->mode = messages::Mode::kPlanned;
  state->feature_count = 3;
  state->feature_error_m = 0.004;
  state->arm_count = 1;
  state->grasp_nodes[0] = 77;
  messages::LoopStatistics stats;
  stats.period_s = 0.002;
  auto goal = std::make_unique<messages::Goal>();
  messages::Command command;
  std::uint64_t command_seq = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  std::uint64_t tick = 0;
  while (g_stop == 0 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(2ms);
    ++tick;
    if (channels->command.sequence() != command_seq && channels->command.read(command, &command_seq)) {
      messages::CommandReply reply;
      reply.request_id = command.request_id;
      reply.accepted = command.kind != messages::CommandKind::kResume;
      set_text(reply.reason,
               reply.accepted ? std::string(dds::command_name(command.kind)) + " accepted" : "not paused");
      (void)channels->replies.try_push(reply);
      std::printf("command id=%llu kind=%s\n", static_cast<unsigned long long>(command.request_id),
                  std::string(dds::command_name(command.kind)).c_str());
      std::fflush(stdout);
    }
    if (channels->goals.try_pop(*goal)) {
      std::printf("goal id=%llu arms=%u method=%s key_points=%u cloud=%u first_target_z=%.6f\n",
                  static_cast<unsigned long long>(goal->request_id), goal->arm_count,
                  goal->method.chars.data(), goal->key_point_count, goal->cloud_count,
                  goal->key_point_count > 0 ? goal->key_point_target_m[0].z
                                            : (goal->cloud_count > 0 ? double{goal->cloud[0].z_m} : 0.0));
      std::fflush(stdout);
      if (answer_goals) (void)channels->replies.try_push(goal_reply(*goal));
    }
    if (tick % 10 == 0) {
      state->step = tick;
      state->time_ns = now_ns();
      (void)channels->tissue_state.try_push(*state);
    }
    if (tick % 50 == 0) {
      stats.time_ns = now_ns();
      stats.steps = tick;
      stats.exec_p50_s = 0.0004;
      stats.exec_p99_s = 0.0009;
      stats.exec_max_s = 0.0012;
      (void)channels->loop_stats.try_push(stats);
      health.time_ns = now_ns();
      (void)channels->health.try_push(health);
    }
    channels->wakeup.notify();
  }
  bridge.stop();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  const bool silent_goals = argc == 6 && std::string_view(argv[5]) == "silent-goals";
  if (argc != 5 && !silent_goals) {
    std::fprintf(stderr,
                 "usage: dds_test_peer publish|fake-daemon CONFIG PREFIX COUNT|SECONDS [silent-goals]\n");
    return 2;
  }
  const std::string mode = argv[1];
  try {
    if (mode == "publish") return run_publish(argv[2], argv[3], std::atoi(argv[4]));
    if (mode == "fake-daemon") return run_fake_daemon(argv[2], argv[3], std::atof(argv[4]), !silent_goals);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dds_test_peer: %s\n", e.what());
    return 1;
  }
  return 2;
}
