#pragma once
// The loop's mode machine: every allowed mode change in one table
// (kTransitionTable in mode_machine.cpp, documented in docs/loop.md). The
// cycle raises events; next_mode() says where an event leads from a mode,
// or nothing if the event is not allowed there (a command is then rejected
// with a reason; a safety event is then irrelevant, e.g. a fault in fault).

#include <cstdint>
#include <optional>

#include "softgrasp/messages/samples.hpp"

namespace softgrasp::loop {

using messages::Mode;

enum class Event : std::uint8_t {
  kTaskReady,  ///< a goal and an accepted plan are both present
  kStart,      ///< operator: start
  kGrasped,    ///< every arm reports kGrasped after closing
  kConverged,  ///< measured RMS feature error ≤ tolerance
  kStalled,    ///< no progress over the stall window
  kPause,      ///< operator: pause
  kResume,     ///< operator: resume (back to the mode paused from)
  kStop,       ///< operator: stop (hold, drop the task)
  kReset,      ///< operator: reset (clear a fault or a finished task)
  kAbort,      ///< operator: abort (quick-stop, fault)
  kFault,      ///< a safety check failed (reason says which)
};

[[nodiscard]] const char* to_string(Event event) noexcept;

/// Where `event` leads from `from`; kResume leads to `paused_from`.
/// nullopt: not allowed in `from`.
[[nodiscard]] std::optional<Mode> next_mode(Mode from, Event event,
                                            Mode paused_from = Mode::kManipulating) noexcept;

/// Modes in which the gripper is engaged with the task (approach or
/// grasp): arm, overrun and command-ring checks fault in these.
[[nodiscard]] bool is_engaged(Mode mode) noexcept;

}  // namespace softgrasp::loop
