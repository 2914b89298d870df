#include "softgrasp/loop/mode_machine.hpp"

#include <array>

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

}  // namespace softgrasp::loop
