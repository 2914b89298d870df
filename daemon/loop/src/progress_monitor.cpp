#include "progress_monitor.hpp"

#include <algorithm>
#include <cmath>

namespace softgrasp::loop::detail {

ProgressMonitor::ProgressMonitor(double convergence_tolerance_m, double stall_window_s,
                                 double stall_min_decrease, double period_s) noexcept
    : tolerance_m_(convergence_tolerance_m),
      window_s_(stall_window_s),
      min_decrease_(stall_min_decrease),
      period_s_(period_s) {}

void ProgressMonitor::restart(double best_rms_m) noexcept {
  best_rms_ = window_start_best_ = best_rms_m;
  window_elapsed_s_ = 0.0;
}

void ProgressMonitor::tick(bool new_frame, double measured_rms_m, std::int64_t now_ns, ModeMachine& modes,
                           CycleOutputs& out) noexcept {
  window_elapsed_s_ += period_s_;  // the stall window counts active time only
  if (new_frame && measured_rms_m >= 0.0) {
    if (measured_rms_m <= tolerance_m_) {
      (void)modes.raise(Event::kConverged, now_ns, out, "converged: RMS feature error %.3f mm <= %.3f mm",
                        1e3 * measured_rms_m, 1e3 * tolerance_m_);
      return;
    }
    best_rms_ = std::min(best_rms_, measured_rms_m);
  }
  if (window_elapsed_s_ < window_s_) return;
  const double before = window_start_best_;
  const double gained = std::isfinite(before) ? (before - best_rms_) / before : 1.0;
  if (gained < min_decrease_) {
    (void)modes.raise(Event::kStalled, now_ns, out,
                      "stalled: best RMS feature error %.3f mm improved by %.2f %% over %.2f s (< %.2f %%)",
                      1e3 * best_rms_, 100.0 * gained, window_elapsed_s_, 100.0 * min_decrease_);
    return;
  }
  window_start_best_ = best_rms_;
  window_elapsed_s_ = 0.0;
}

}  // namespace softgrasp::loop::detail
