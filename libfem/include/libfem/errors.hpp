#pragma once
// User errors vs invariants (as Drake separates them):
//  - InputError: something the user supplied is wrong (a mesh file, a scene,
//    a CLI argument). Thrown at setup only; the message names the file, the
//    field or element, and what was expected.
//  - SOFTGRASP_FEM_INVARIANT: a bug in softgrasp itself. Aborts with the
//    source location; never used for user input.
// The per-step path never throws: it returns status values.

#include <source_location>
#include <stdexcept>
#include <string>

namespace softgrasp::fem {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A mesh file is malformed or describes an invalid mesh.
class MeshError : public InputError {
 public:
  using InputError::InputError;
};

/// A scene file (YAML) is malformed or refers to something that does not exist.
class SceneError : public InputError {
 public:
  using InputError::InputError;
};

[[noreturn]] void invariant_failed(const char* condition, const std::source_location& where);

}  // namespace softgrasp::fem

#define SOFTGRASP_FEM_INVARIANT(cond) \
  ((cond) ? static_cast<void>(0) : ::softgrasp::fem::invariant_failed(#cond, std::source_location::current()))
