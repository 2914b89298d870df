#pragma once
// ProgressMonitor: is the manipulation done? Converged when the measured RMS
// feature error of a new camera frame is within the tolerance; stalled when
// the best measured error improved by less than the minimum relative
// decrease over a window of active manipulation (held ticks do not count).
// Judged on measurements only, never on the model's estimate.
// Allocation-free, noexcept.

#include "softgrasp/config/cell_config.hpp"
#include "softgrasp/loop/cycle_io.hpp"
#include "softgrasp/loop/mode_machine.hpp"

namespace softgrasp::loop::detail {

class ProgressMonitor {
 public:
  ProgressMonitor(double convergence_tolerance_m, double stall_window_s, double stall_min_decrease,
                  double period_s) noexcept;

  /// A new window from `best_rms_m` (infinity: nothing measured yet).
  void restart(double best_rms_m) noexcept;
  /// One active manipulating tick; `measured_rms_m` (< 0: none yet) counts
  /// when `new_frame`. Raises kConverged or kStalled on `modes`.
  void tick(bool new_frame, double measured_rms_m, std::int64_t now_ns, ModeMachine& modes,
            CycleOutputs& out) noexcept;

 private:
  double tolerance_m_, window_s_, min_decrease_, period_s_;
  double best_rms_ = 0.0, window_start_best_ = 0.0, window_elapsed_s_ = 0.0;
};

}  // namespace softgrasp::loop::detail
