#pragma once
// LoopCliOptions (commands.hpp) → sim::ClosedLoopOptions, with the
// errors naming the command-line option.

#include <fmt/format.h>

#include <cmath>

#include "commands.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/sim/closed_loop.hpp"

namespace softgrasp::cli {

inline sim::ClosedLoopOptions closed_loop_options(const LoopCliOptions& in) {
  sim::ClosedLoopOptions o;
  o.world_material = in.world_material;
  if (!std::isfinite(in.world_stiffness) || in.world_stiffness <= 0.0) {
    throw core::InputError(fmt::format("--world-stiffness {}: expected a factor > 0", in.world_stiffness));
  }
  o.world_stiffness_scale = in.world_stiffness;
  if (in.max_steps < 1) throw core::InputError(fmt::format("--max-steps {}: expected >= 1", in.max_steps));
  o.max_steps = in.max_steps;
  if (!std::isfinite(in.step_bound) || in.step_bound < 0.0) {
    throw core::InputError(
        fmt::format("--step-bound {}: expected a length >= 0 m (0: default)", in.step_bound));
  }
  o.controller.step_bound = in.step_bound;
  o.adaptive_step = in.adaptive_step;
  o.update = in.controller_update;
  return o;
}

}  // namespace softgrasp::cli
