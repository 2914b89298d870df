#pragma once
// The loop's mode machine: every allowed mode change in one table
// (kTransitionTable in mode_machine.cpp, documented in docs/loop.md). The
// cycle raises events; next_mode() says where an event leads from a mode,
// or nothing if the event is not allowed there (a command is then rejected
// with a reason; a safety event is then irrelevant, e.g. a fault in fault).
// ModeMachine holds the cycle's mode and writes every change, and every
// event that does not change it but must not be silent, with its reason
// into the tick's outputs.

#include <cstdint>
#include <optional>

#include "softgrasp/loop/cycle_io.hpp"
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

/// The cycle's mode and the mode it was paused from. Allocation-free,
/// noexcept: reasons are formatted into the fixed-size transition records.
class ModeMachine {
 public:
  [[nodiscard]] Mode mode() const noexcept { return mode_; }
  [[nodiscard]] Mode paused_from() const noexcept { return paused_from_; }
  /// The gripper holds the tissue: manipulating, converged, stalled, or
  /// paused from manipulating.
  [[nodiscard]] bool grasp_held() const noexcept;
  /// +1 per raised event (a mode change, or reset in idle): a piece that
  /// reports a state once per mode (a hold) starts again when this moves.
  [[nodiscard]] std::uint64_t changes() const noexcept { return changes_; }

  /// Raises `event`: if next_mode() allows it, changes the mode and records
  /// the transition with its reason (printf `format`) in `out` (while there
  /// is room, kMaxTransitionsPerTick). False (nothing changes) if not allowed.
  bool raise(Event event, std::int64_t now_ns, CycleOutputs& out, const char* format, ...) noexcept
      __attribute__((format(printf, 5, 6)));
  /// Records an event that does not change the mode (a transition from the
  /// mode to itself) with its reason.
  void note(std::int64_t now_ns, CycleOutputs& out, const char* format, ...) noexcept
      __attribute__((format(printf, 4, 5)));

 private:
  Mode mode_ = Mode::kIdle;
  Mode paused_from_ = Mode::kManipulating;
  std::uint64_t changes_ = 0;
};

}  // namespace softgrasp::loop
