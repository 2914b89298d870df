// `softgrasp monitor`: a live terminal view of the daemon from DDS: mode
// (and the last transition's reason), tissue-state errors, loop
// statistics, per-component health, the latest plan and the latest replies
// to commands and goals. Redraws in place on a terminal, appends blocks
// otherwise. --once / --count N / --timeout S make it end by itself (tests,
// scripts); otherwise it runs until Ctrl-C.
//
// Units as the paper's: e_f = sum over the features of the squared
// distance to the target [m^2] (what the planner predicts), e_s = e_f / n_f
// [m^2] (eq. 15); the tissue state carries the RMS distance sqrt(e_s) [m],
// shown in mm.

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "commands.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/dds/endpoint.hpp"
#include "softgrasp/dds/errors.hpp"
#include "softgrasp/dds/sample_text.hpp"
#include "softgrasp/dds/topic_qos.hpp"

namespace softgrasp::cli {

using dds::health_name;
using dds::mode_name;
using dds::seconds;
using dds::text_of;

namespace {

volatile std::sig_atomic_t g_interrupted = 0;
void on_interrupt(int /*signal*/) { g_interrupted = 1; }

/// Replies shown, the latest last (the topic keeps 16 for late joiners).
constexpr std::size_t kShownReplies = 5;

struct View {
  std::unique_ptr<messages::TissueState> state;
  std::optional<messages::LoopStatistics> stats;
  std::optional<messages::ModeTransition> transition;
  std::unique_ptr<messages::GraspPlan> plan;
  std::map<std::string, messages::Health, std::less<>> health;
  std::deque<messages::CommandReply> replies;
  std::uint32_t state_deadline_missed = 0;
  std::uint32_t health_writers_alive = 0;
  std::uint32_t reply_writers_matched = 0;
  [[nodiscard]] bool empty() const {
    return !state && !stats && !transition && !plan && health.empty() && replies.empty();
  }
  /// What --once waits for: the state, the health when a health writer is
  /// alive, the loop statistics, and replies when a reply writer matched:
  /// its transient-local history may arrive after the state on a loaded
  /// machine (a daemon that never replied costs the wait's bound).
  [[nodiscard]] bool complete() const {
    return state && (health_writers_alive == 0 || !health.empty()) && stats &&
           (reply_writers_matched == 0 || !replies.empty());
  }
};

/// "0.632 mm" for a length in m.
std::string mm(double m) { return fmt::format("{:.3f} mm", m * 1e3); }

std::string render(const View& v, const DdsCliOptions& dds, const std::string& source) {
  std::string out =
      fmt::format("softgrasp monitor  prefix {}  domain {}  ({})\n", dds.prefix, dds.domain, source);
  if (v.state) {
    const auto& s = *v.state;
    out += fmt::format(
        "mode  {:<13} step {:<9} rms feature error {}  e_s {:.3g} m^2  Chamfer {}  W {}\n", mode_name(s.mode),
        s.step, mm(s.feature_error_m), s.shape_error_m2, s.chamfer_m > 0.0 ? mm(s.chamfer_m) : "- (no cloud)",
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
    const auto& p = *v.plan;
    std::string nodes;
    for (std::uint32_t a = 0; a < p.arm_count && a < messages::kMaxArms; ++a) {
      nodes += fmt::format("{}{}", a == 0 ? "" : ",", p.chosen_nodes[a]);
    }
    std::string predicted = "-";
    if (p.ranking_count > 0) {
      const double e_f = p.ranking[0].predicted_error;  // m^2, summed over the features
      predicted = fmt::format("{:.3g} m^2", e_f);
      const std::uint32_t n_f = v.state ? v.state->feature_count : 0;
      if (n_f > 0 && e_f >= 0.0) {
        predicted += fmt::format(" (rms {} over {} features)", mm(std::sqrt(e_f / n_f)), n_f);
      }
    }
    out += fmt::format("plan  request {}  method {}  grasp {}  predicted e_f {}  ({:.1f} ms)\n", p.request_id,
                       text_of(p.method), nodes.empty() ? "-" : nodes, predicted, p.total_ms);
  }
  if (!v.replies.empty()) {
    out += "replies  (latest last)\n";
    for (const messages::CommandReply& r : v.replies) {
      out += fmt::format("  request {:<20} {}: {}\n", r.request_id, r.accepted ? "accepted" : "rejected",
                         text_of(r.reason));
    }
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
    dds::Reader<dds::CommandReplyTopic> replies(participant, prefix);

    const bool tty = ::isatty(STDOUT_FILENO) == 1;
    const auto start = std::chrono::steady_clock::now();
    const auto refresh = std::chrono::milliseconds(options.once || options.count > 0 ? 50 : 500);
    // --once waits for a complete view (View::complete) for at most the
    // loop_stats deadline (the daemon publishes them every
    // dds.stats_period_s, which must be shorter), and at least 1 s for the
    // transient-local health; then it shows what it has.
    const auto once_until =
        start + seconds(std::max(1.0, dds::topic_qos(dds::TopicId::kLoopStatistics).deadline_s));
    const auto timed_out = [&] {
      return options.timeout_s > 0 && std::chrono::steady_clock::now() - start >= seconds(options.timeout_s);
    };
    View view;
    auto state = std::make_unique<messages::TissueState>();
    auto plan = std::make_unique<messages::GraspPlan>();
    int printed = 0;
    bool fresh = false;
    const auto show = [&] {
      fresh = false;
      if (tty && blocks == 0) fmt::print("\x1b[H\x1b[2J");
      fmt::print("{}", render(view, options.dds, participant.config_source()));
      if (!tty || blocks != 0) fmt::print("\n");
      std::fflush(stdout);
      ++printed;
    };
    while (g_interrupted == 0 && !timed_out()) {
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
      messages::CommandReply r;
      while (replies.take(r) == dds::TakeResult::kSample) {
        view.replies.push_back(r);
        if (view.replies.size() > kShownReplies) view.replies.pop_front();
        fresh = true;
      }
      view.state_deadline_missed = states.deadline_missed_total();
      view.health_writers_alive = health.alive_writers();
      view.reply_writers_matched = replies.matched();
      if (!fresh) continue;
      if (options.once && !view.complete() && std::chrono::steady_clock::now() < once_until) continue;
      show();
      if (blocks > 0 && printed >= blocks) return kExitOk;
    }
    if (view.empty()) {
      fmt::print(stderr, "softgrasp monitor: nothing received on '{}/...' ({})\n", prefix,
                 participant.config_source());
      return kExitTimeout;
    }
    // --once that ran out of time while waiting for the rest: what came.
    if (options.once && printed == 0) {
      show();
      return kExitOk;
    }
    if (blocks > 0 && printed < blocks) return kExitTimeout;
    return kExitOk;
  } catch (...) {
    return report_exception("monitor");
  }
}

}  // namespace softgrasp::cli
