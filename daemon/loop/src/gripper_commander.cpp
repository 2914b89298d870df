#include "gripper_commander.hpp"

#include "cycle_math.hpp"

namespace softgrasp::loop::detail {

void GripperCommander::keep_orientation(const CycleInputs& in) noexcept {
  for (int a = 0; a < num_arms_; ++a) {
    const auto k = static_cast<std::size_t>(a);
    orientation_[k] = in.arm[k]->gripper_orientation;
  }
}

std::uint32_t GripperCommander::write(std::int64_t now_ns, const Eigen::VectorXd& setpoints,
                                      CycleOutputs& out) noexcept {
  for (int a = 0; a < num_arms_; ++a) {
    const auto k = static_cast<std::size_t>(a);
    ipc::GripperCommand& c = out.commands[k];
    c = ipc::GripperCommand{};
    c.time_ns = now_ns;
    // c.sequence is the ring's: LoopIo::write stamps it (cycles are swapped, rings stay).
    c.reference = ipc::PoseReference::kAbsolute;
    c.gripper = jaws_;
    if (quick_stop_pending_) {
      c.mode = ipc::CommandMode::kQuickStop;
      c.gripper = ipc::GripperAction::kKeep;
    } else if (move_) {
      c.mode = ipc::CommandMode::kMove;
      c.position_m = to_vec3(setpoints.segment<3>(3 * a));
      c.orientation = orientation_[k];
    } else {
      c.mode = ipc::CommandMode::kHold;
    }
  }
  quick_stop_pending_ = false;
  out.command_count = static_cast<std::uint32_t>(num_arms_);
  return out.command_count;
}

}  // namespace softgrasp::loop::detail
