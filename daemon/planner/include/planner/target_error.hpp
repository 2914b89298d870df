#pragma once
// The error every target input path throws (key-point CSV, point-cloud
// files, registration preconditions). It is an InputError (libfem/errors.hpp)
// so a caller that handles every user error alike can catch that; its
// message names the file, the line or field, and what was expected, e.g.
//   "keys.csv: line 4: column 'ty': expected a number, got 'abc'".
// Setup-time only: nothing here is on the real-time path.

#include "libfem/errors.hpp"

namespace softgrasp::planner {

class TargetError : public fem::InputError {
 public:
  using fem::InputError::InputError;
};

}  // namespace softgrasp::planner
