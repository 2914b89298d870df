// `softgrasp monitor`: a live terminal view of the daemon from DDS: mode
// (and the last transition's reason), tissue-state errors, loop
// statistics, per-component health, the latest plan. Redraws in place on
// a terminal, appends blocks otherwise. --once / --count N / --timeout S
// make it end by itself (tests, scripts); otherwise it runs until Ctrl-C.

#include <fmt/format.h>
#include <unistd.h>

#include <csignal>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "commands.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/dds/endpoint.hpp"
#include "softgrasp/dds/errors.hpp"
#include "softgrasp/dds/sample_text.hpp"

namespace softgrasp::cli {

using dds::health_name;
using dds::mode_name;
using dds::seconds;
using dds::text_of;

namespace {

volatile std::sig_atomic_t g_interrupted = 0;
void on_interrupt(int /*signal*/) { g_interrupted = 1; }

struct View {
  std::unique_ptr<messages::TissueState> state;
  std::optional<messages::LoopStatistics> stats;
  std::optional<messages::ModeTransition> transition;
  std::unique_ptr<messages::GraspPlan> plan;
  std::map<std::string, messages::Health, std::less<>> health;
  std::uint32_t state_deadline_missed = 0;
  std::uint32_t health_writers_alive = 0;
  [[nodiscard]] bool empty() const { return !state && !stats && !transition && !plan && health.empty(); }
};

std::string render(const View& v, const DdsCliOptions& dds, const std::string& source) {
  std::string out =
      fmt::format("softgrasp monitor  prefix {}  domain {}  ({})\n", dds.prefix, dds.domain, source);
  if (v.state) {
    const auto& s = *v.state;
    out += fmt::format(
        "mode  {:<13} step {:<9} e_f {:.3f} mm  e_s {:.3g} m^2  Chamfer {:.3f} mm  W {}\n", mode_name(s.mode),
        s.step, s.feature_error_m * 1e3, s.shape_error_m2, s.chamfer_m * 1e3,
        s.compliance_age_s < 0.0 ? std::string("at rest") : fmt::format("age {:.3f} s", s.compliance_age_s));
    std::string nodes;
    for (std::uint32_t a = 0; a < s.arm_count && a < messages::kMaxArms; ++a) {
      // kNoGraspNode: no plan in force (idle, after stop / reset).
      const auto node =
          s.grasp_nodes[a] == messages::kNoGraspNode ? std::string("none") : std::to_string(s.grasp_nodes[a]);
      nodes += fmt::format("{}{} -> ({:.4f}, {:.4f}, {:.4f}) m", a == 0 ? "" : "; ", node,
                           s.last_command_m[a].x, s.last_command_m[a].y, s.last_command_m[a].z);
    }
    out += fmt::format("      features {}  grasp {}\n", s.feature_count, nodes.empty() ? "-" : nodes);
  } else {
    out += "mode  (no tissue state yet)\n";
  }
  if (v.transition) {
    out += fmt::format("last transition  {} -> {}: {}\n", mode_name(v.transition->from),
                       mode_name(v.transition->to), text_of(v.transition->reason));
  }
  if (v.stats) {
    const auto& l = *v.stats;
    out += fmt::format(
        "loop  period {:.3f} ms  steps {}  overruns {}  exec p50/p99/max {:.3f}/{:.3f}/{:.3f} ms  "
        "late p50/p99/max {:.1f}/{:.1f}/{:.1f} us\n",
        l.period_s * 1e3, l.steps, l.overruns, l.exec_p50_s * 1e3, l.exec_p99_s * 1e3, l.exec_max_s * 1e3,
        l.lateness_p50_s * 1e6, l.lateness_p99_s * 1e6, l.lateness_max_s * 1e6);
  } else {
    out += "loop  (no statistics yet)\n";
  }
  out += fmt::format("health  ({} writer(s) alive)\n", v.health_writers_alive);
  for (const auto& [name, h] : v.health) {
    out += fmt::format("  {:<14} {:<8} faults 0x{:08x}  {}\n", name, health_name(h.state), h.fault_codes,
                       text_of(h.text));
  }
  if (v.plan) {
    std::string nodes;
    for (std::uint32_t a = 0; a < v.plan->arm_count && a < messages::kMaxArms; ++a) {
      nodes += fmt::format("{}{}", a == 0 ? "" : ",", v.plan->chosen_nodes[a]);
    }
    out += fmt::format("plan  request {}  method {}  grasp {}  predicted e_f {:.3f} mm  ({:.1f} ms)\n",
                       v.plan->request_id, text_of(v.plan->method), nodes,
                       v.plan->ranking_count > 0 ? v.plan->ranking[0].predicted_error * 1e3 : 0.0,
                       v.plan->total_ms);
  }
  if (v.state_deadline_missed > 0) {
    out += fmt::format("warning: tissue_state deadline missed {} time(s) (daemon silent or overloaded)\n",
                       v.state_deadline_missed);
  }
  return out;
}

}  // namespace

int run_monitor(const MonitorOptions& options) {
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  const int blocks = options.once ? 1 : options.count;  // 0: unlimited
  try {
    const dds::Participant participant(dds::ParticipantSettings{options.dds.config, options.dds.domain});
    const std::string& prefix = options.dds.prefix;
    dds::Reader<dds::TissueStateTopic> states(participant, prefix);
    dds::Reader<dds::LoopStatisticsTopic> stats(participant, prefix);
    dds::Reader<dds::ModeTransitionTopic> transitions(participant, prefix);
    dds::Reader<dds::HealthTopic> health(participant, prefix);
    dds::Reader<dds::GraspPlanTopic> plans(participant, prefix);

    const bool tty = ::isatty(STDOUT_FILENO) == 1;
    const auto start = std::chrono::steady_clock::now();
    const auto refresh = std::chrono::milliseconds(options.once || options.count > 0 ? 50 : 500);
    View view;
    auto state = std::make_unique<messages::TissueState>();
    auto plan = std::make_unique<messages::GraspPlan>();
    int printed = 0;
    bool fresh = false;
    while (g_interrupted == 0) {
      if (options.timeout_s > 0 && std::chrono::steady_clock::now() - start >= seconds(options.timeout_s))
        break;
      (void)states.wait(refresh);
      while (states.take(*state) == dds::TakeResult::kSample) {
        if (!view.state) view.state = std::make_unique<messages::TissueState>();
        *view.state = *state;
        fresh = true;
      }
      messages::LoopStatistics l;
      while (stats.take(l) == dds::TakeResult::kSample) {
        view.stats = l;
        fresh = true;
      }
      messages::ModeTransition t;
      while (transitions.take(t) == dds::TakeResult::kSample) {
        view.transition = t;
        fresh = true;
      }
      messages::Health h;
      while (health.take(h) == dds::TakeResult::kSample) {
        view.health[std::string(text_of(h.component))] = h;
        fresh = true;
      }
      while (plans.take(*plan) == dds::TakeResult::kSample) {
        if (!view.plan) view.plan = std::make_unique<messages::GraspPlan>();
        *view.plan = *plan;
        fresh = true;
      }
      view.state_deadline_missed = states.deadline_missed_total();
      view.health_writers_alive = health.alive_writers();
      // --once: wait (up to 1 s) for the state (the daemon publishes it every
      // step) and, when a health writer is alive, for its transient-local
      // health samples, so the one block shows the mode and the health.
      const bool incomplete = !view.state || (view.health_writers_alive > 0 && view.health.empty());
      if (!fresh || (options.once && incomplete && std::chrono::steady_clock::now() - start < seconds(1.0)))
        continue;
      fresh = false;
      if (tty && blocks == 0) fmt::print("\x1b[H\x1b[2J");
      fmt::print("{}", render(view, options.dds, participant.config_source()));
      if (!tty || blocks != 0) fmt::print("\n");
      std::fflush(stdout);
      if (blocks > 0 && ++printed >= blocks) return kExitOk;
    }
    if (view.empty()) {
      fmt::print(stderr, "softgrasp monitor: nothing received on '{}/...' ({})\n", prefix,
                 participant.config_source());
      return kExitTimeout;
    }
    if (blocks > 0 && printed < blocks) return kExitTimeout;
    return kExitOk;
  } catch (...) {
    return report_exception("monitor");
  }
}

}  // namespace softgrasp::cli
