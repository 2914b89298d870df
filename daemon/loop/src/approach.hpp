#pragma once
// Approach: from `start` to a confirmed grasp. The setpoint of each arm moves
// to its grasp point at a bounded speed with open jaws; once every setpoint
// is there and every gripper within the tolerance, the jaws close, and the
// grasp is confirmed when every arm reports kGrasped. An arm that closes
// empty, or no confirmation within the grasp timeout, is a fault.
// Allocation-free, noexcept after construction.

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "softgrasp/loop/cycle_io.hpp"
#include "softgrasp/loop/mode_machine.hpp"

namespace softgrasp::loop::detail {

class Approach {
 public:
  /// What the arms do after this tick.
  enum class Outcome : std::uint8_t {
    kMoving,   ///< moving to the grasp points, jaws open
    kClosing,  ///< at the grasp points, jaws closing
    kGrasped,  ///< every arm grasped (Event::kGrasped raised): hold
    kFault,    ///< missed grasp or timeout (Event::kFault raised): hold
  };

  /// `max_step_m`: largest setpoint motion per tick [m]; `tolerance_m`: a
  /// gripper this close to its grasp point has arrived [m];
  /// `grasp_timeout_s`: closing without kGrasped for longer is a fault [s];
  /// `grasp_ids`: mesh node tags of the grasps (for the reasons).
  Approach(double max_step_m, double tolerance_m, double grasp_timeout_s,
           std::vector<std::uint32_t> grasp_ids);

  /// Starts towards `grasp_points` (cell frame, 3 per arm) from the
  /// grippers' positions, which become the setpoints.
  void begin(const CycleInputs& in, const Eigen::VectorXd& grasp_points, Eigen::VectorXd& setpoints) noexcept;
  /// One tick: moves `setpoints` (cell frame), closes when arrived, checks
  /// the grasp; raises kGrasped or kFault on `modes`.
  Outcome tick(const CycleInputs& in, Eigen::VectorXd& setpoints, ModeMachine& modes,
               CycleOutputs& out) noexcept;

 private:
  enum class Phase : std::uint8_t { kMoving, kClosing };

  double max_step_m_;
  double tolerance_m_;
  double grasp_timeout_s_;
  std::vector<std::uint32_t> grasp_ids_;
  Eigen::VectorXd targets_;  // grasp points, cell frame, 3 per arm [m]
  Phase phase_ = Phase::kMoving;
  std::int64_t closing_since_ns_ = 0;
};

}  // namespace softgrasp::loop::detail
