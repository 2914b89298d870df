#pragma once
// LoopCliOptions (commands.hpp) → planner::ClosedLoopOptions, with the
// errors naming the command-line option.

#include <fmt/format.h>

#include <cmath>

#include "commands.hpp"
#include "libfem/errors.hpp"
#include "libfem/material.hpp"
#include "planner/closed_loop.hpp"

namespace softgrasp::cli {

inline planner::ClosedLoopOptions closed_loop_options(const LoopCliOptions& in) {
  planner::ClosedLoopOptions o;
  if (!fem::parse_material_model(in.world_material, o.world_material)) {
    throw fem::InputError(
        fmt::format("--world-material '{}': expected linear, corotational or neohookean", in.world_material));
  }
  if (!std::isfinite(in.world_stiffness) || in.world_stiffness <= 0.0) {
    throw fem::InputError(fmt::format("--world-stiffness {}: expected a factor > 0", in.world_stiffness));
  }
  o.world_stiffness_scale = in.world_stiffness;
  if (in.max_steps < 1) throw fem::InputError(fmt::format("--max-steps {}: expected >= 1", in.max_steps));
  o.max_steps = in.max_steps;
  if (!std::isfinite(in.step_bound) || in.step_bound < 0.0) {
    throw fem::InputError(
        fmt::format("--step-bound {}: expected a length >= 0 m (0: default)", in.step_bound));
  }
  o.controller.step_bound = in.step_bound;
  o.adaptive_step = in.adaptive_step;
  if (in.controller_update == "model") {
    o.update = planner::ControllerUpdate::kModelPropagation;
  } else if (in.controller_update == "world") {
    o.update = planner::ControllerUpdate::kWorldPositions;
  } else {
    throw fem::InputError(
        fmt::format("--controller-update '{}': expected model or world", in.controller_update));
  }
  return o;
}

}  // namespace softgrasp::cli
