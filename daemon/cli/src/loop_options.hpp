#pragma once
// LoopCliOptions (commands.hpp) → sim::ClosedLoopOptions. The values are in
// their ranges already (main.cpp, option_ranges.hpp).

#include "commands.hpp"
#include "softgrasp/sim/closed_loop.hpp"

namespace softgrasp::cli {

inline sim::ClosedLoopOptions closed_loop_options(const LoopCliOptions& in) {
  sim::ClosedLoopOptions o;
  o.world_material = in.world_material;
  o.world_stiffness_scale = in.world_stiffness;
  o.max_steps = in.max_steps;
  o.controller.step_bound = in.step_bound;
  o.adaptive_step = in.adaptive_step;
  o.update = in.controller_update;
  return o;
}

}  // namespace softgrasp::cli
