#pragma once
// The one exception root of softgrasp, with the two branches a caller must
// tell apart (as libfranka's franka::Exception, and Drake's split of user
// errors from invariants):
//
//  - InputError: something a user supplied is wrong (a mesh, scene or cell
//    file, a point cloud, a command-line value, a DDS goal). The message
//    names the file or message, the field (line, key path, column) and what
//    was expected, e.g.
//      "cell.yaml: realtime.policy: expected enforce or best_effort, got 'fast' (line 12)".
//    Retrying with the same input fails the same way.
//  - SystemError: the system failed underneath correct input (an OS call, a
//    DDS call, an external program such as CalculiX). The message names the
//    call, the subject and the system's reason; error_number() keeps errno
//    (or the library's code) when there is one.
//
// Both are thrown at setup only. Per-step paths never throw: they return
// status values. A bug in softgrasp itself is neither: SOFTGRASP_INVARIANT
// aborts with the source location.

#include <source_location>
#include <stdexcept>
#include <string>

#include "softgrasp/core/error.hpp"

namespace softgrasp::core {

/// Root of every exception a softgrasp library throws.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad input: the message names the file or message, the field and what was expected.
class InputError : public Error {
 public:
  using Error::Error;
};

/// A system failure underneath valid input.
class SystemError : public Error {
 public:
  /// `error_number`: errno or the failing library's return code (0: none).
  explicit SystemError(const std::string& what, int error_number = 0)
      : Error(what), error_number_(error_number) {}
  [[nodiscard]] int error_number() const noexcept { return error_number_; }

 private:
  int error_number_ = 0;
};

/// "<call> failed: <strerror> (errno N)": the tail of a SystemError message for an OS call.
[[nodiscard]] std::string errno_text(int error_number);

[[noreturn]] void invariant_failed(const char* condition, const std::source_location& where) noexcept;

}  // namespace softgrasp::core

/// Checks an internal invariant (never user input): aborts with the source location.
#define SOFTGRASP_INVARIANT(cond) \
  ((cond) ? static_cast<void>(0)  \
          : ::softgrasp::core::invariant_failed(#cond, std::source_location::current()))
