#pragma once
// GripperCommander: what each arm is told this tick — hold, move to the
// setpoint, or one quick stop after an abort — written for every arm on
// every tick (the arm driver's command watchdog sees the loop alive). The
// orientation is held at the arm's orientation when the approach started
// (the controller is position-only, as in the paper). Allocation-free,
// noexcept after construction.

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "softgrasp/ipc/payloads.hpp"
#include "softgrasp/loop/cycle_io.hpp"

namespace softgrasp::loop::detail {

class GripperCommander {
 public:
  explicit GripperCommander(int num_arms) noexcept : num_arms_(num_arms) {}

  /// Hold, jaws kept (what every tick starts with).
  void hold() noexcept {
    move_ = false;
    jaws_ = ipc::GripperAction::kKeep;
  }
  /// Move to the setpoints with `jaws`.
  void move(ipc::GripperAction jaws) noexcept {
    move_ = true;
    jaws_ = jaws;
  }
  /// The next write is a quick stop (then hold).
  void quick_stop() noexcept { quick_stop_pending_ = true; }
  /// The orientations to hold from now on: the arms' current ones.
  void keep_orientation(const CycleInputs& in) noexcept;

  /// One command per arm into `out` (setpoints: cell frame, 3 per arm [m]);
  /// returns how many were written.
  std::uint32_t write(std::int64_t now_ns, const Eigen::VectorXd& setpoints, CycleOutputs& out) noexcept;

 private:
  int num_arms_;
  bool move_ = false;
  ipc::GripperAction jaws_ = ipc::GripperAction::kKeep;
  bool quick_stop_pending_ = false;
  std::array<ipc::Quaternion, kMaxArms> orientation_{};
};

}  // namespace softgrasp::loop::detail
