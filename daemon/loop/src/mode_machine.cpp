#include "softgrasp/loop/mode_machine.hpp"

#include <array>
#include <cstdarg>
#include <cstdio>

namespace softgrasp::loop {
namespace {

constexpr std::uint16_t bit(Mode m) { return static_cast<std::uint16_t>(1u << static_cast<unsigned>(m)); }

constexpr std::uint16_t kAll = bit(Mode::kIdle) | bit(Mode::kPlanned) | bit(Mode::kApproaching) |
                               bit(Mode::kManipulating) | bit(Mode::kConverged) | bit(Mode::kStalled) |
                               bit(Mode::kPaused) | bit(Mode::kFault);
constexpr std::uint16_t kEngaged = bit(Mode::kApproaching) | bit(Mode::kManipulating) |
                                   bit(Mode::kConverged) | bit(Mode::kStalled) | bit(Mode::kPaused);

struct Rule {
  Event event;
  std::uint16_t from;  // bit set of modes the event is allowed in
  Mode to;
  bool to_paused_from;  // kResume: back to the mode paused from
};

// THE transition table (docs/loop.md, "Modes", mirrors it). Anything not
// listed is not allowed: a command is rejected, a fault in fault is moot.
constexpr std::array kTransitionTable{
    Rule{Event::kTaskReady, bit(Mode::kIdle), Mode::kPlanned, false},
    Rule{Event::kStart, bit(Mode::kPlanned), Mode::kApproaching, false},
    Rule{Event::kGrasped, bit(Mode::kApproaching), Mode::kManipulating, false},
    Rule{Event::kConverged, bit(Mode::kManipulating), Mode::kConverged, false},
    Rule{Event::kStalled, bit(Mode::kManipulating), Mode::kStalled, false},
    Rule{Event::kPause, bit(Mode::kApproaching) | bit(Mode::kManipulating), Mode::kPaused, false},
    Rule{Event::kResume, bit(Mode::kPaused), Mode::kManipulating, true},
    Rule{Event::kStop, static_cast<std::uint16_t>(kEngaged | bit(Mode::kPlanned)), Mode::kIdle, false},
    Rule{Event::kReset,
         bit(Mode::kIdle) | bit(Mode::kPlanned) | bit(Mode::kConverged) | bit(Mode::kStalled) |
             bit(Mode::kFault),
         Mode::kIdle, false},
    Rule{Event::kAbort, static_cast<std::uint16_t>(kAll & ~bit(Mode::kFault)), Mode::kFault, false},
    Rule{Event::kFault, static_cast<std::uint16_t>(kAll & ~bit(Mode::kFault)), Mode::kFault, false},
};

}  // namespace

const char* to_string(Event event) noexcept {
  switch (event) {
    case Event::kTaskReady:
      return "task_ready";
    case Event::kStart:
      return "start";
    case Event::kGrasped:
      return "grasped";
    case Event::kConverged:
      return "converged";
    case Event::kStalled:
      return "stalled";
    case Event::kPause:
      return "pause";
    case Event::kResume:
      return "resume";
    case Event::kStop:
      return "stop";
    case Event::kReset:
      return "reset";
    case Event::kAbort:
      return "abort";
    case Event::kFault:
      return "fault";
  }
  return "unknown";
}

std::optional<Mode> next_mode(Mode from, Event event, Mode paused_from) noexcept {
  for (const Rule& r : kTransitionTable) {
    if (r.event == event && (r.from & bit(from)) != 0) return r.to_paused_from ? paused_from : r.to;
  }
  return std::nullopt;
}

bool is_engaged(Mode mode) noexcept { return (kEngaged & bit(mode)) != 0; }

bool ModeMachine::grasp_held() const noexcept {
  return mode_ == Mode::kManipulating || mode_ == Mode::kConverged || mode_ == Mode::kStalled ||
         (mode_ == Mode::kPaused && paused_from_ == Mode::kManipulating);
}

namespace {

// One transition record, while there is room in `out`.
void record(CycleOutputs& out, std::int64_t now_ns, Mode from, Mode to, const char* format,
            va_list args) noexcept {
  if (out.transition_count >= kMaxTransitionsPerTick) return;
  messages::ModeTransition& t = out.transitions[out.transition_count++];
  t.time_ns = now_ns;
  t.from = from;
  t.to = to;
  std::vsnprintf(t.reason.chars.data(), t.reason.chars.size(), format, args);
}

}  // namespace

bool ModeMachine::raise(Event event, std::int64_t now_ns, CycleOutputs& out, const char* format,
                        ...) noexcept {
  const std::optional<Mode> next = next_mode(mode_, event, paused_from_);
  if (!next) return false;
  va_list args;
  va_start(args, format);
  record(out, now_ns, mode_, *next, format, args);
  va_end(args);
  if (event == Event::kPause) paused_from_ = mode_;
  mode_ = *next;
  ++changes_;
  return true;
}

void ModeMachine::note(std::int64_t now_ns, CycleOutputs& out, const char* format, ...) noexcept {
  va_list args;
  va_start(args, format);
  record(out, now_ns, mode_, mode_, format, args);
  va_end(args);
}

}  // namespace softgrasp::loop
