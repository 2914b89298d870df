#pragma once
// Setup-time errors of the realtime runtime. Thrown only while the daemon
// starts (never on the loop thread); each message names the file, the key
// path and what was expected, e.g.
// "cell.yaml: realtime.policy: expected enforce or best_effort, got 'fast' (line 12)".

#include <stdexcept>

namespace softgrasp::rt {

/// A cell config file is missing, malformed or holds an invalid value.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// `realtime.policy: enforce` and a realtime setting could not be applied.
class RealtimeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace softgrasp::rt
