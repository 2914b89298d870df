#pragma once
// The error the grasp planner and the closed-loop simulation throw at setup
// for bad input (a grasp on a fixed node, k outside [1, n_c], an unknown
// method, a target with too few features, a non-finite bound). It is an
// InputError (libfem/errors.hpp), so callers that treat every user error
// alike can catch that; the message names the input, the field and what
// was expected. The per-step paths (CandidateCompliance::compute,
// GraspController::step) never throw: they return statuses.

#include "libfem/errors.hpp"

namespace softgrasp::planner {

class PlannerError : public fem::InputError {
 public:
  using fem::InputError::InputError;
};

}  // namespace softgrasp::planner
