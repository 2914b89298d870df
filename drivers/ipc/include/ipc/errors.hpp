#pragma once
// Setup errors of the shared-memory channels. Only constructors (open,
// create) throw; the per-tick read/write path reports status values
// (read_status.hpp) and never throws.

#include <stdexcept>
#include <string>
#include <string_view>

namespace softgrasp::ipc {

/// Base of every exception thrown by softgrasp::ipc.
class IpcError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A caller-supplied setting is invalid: segment name, group, ring capacity.
/// The message names the channel, the setting and what was expected.
class ConfigError : public IpcError {
 public:
  using IpcError::IpcError;
};

/// An OS call failed while setting a channel up (shm_open, ftruncate, mmap,
/// fchown, ...). The message names the channel, the call and the errno text,
/// e.g. "ipc channel '/softgrasp.cell1.arm_state': shm_open(O_RDONLY) failed:
/// Permission denied (errno 13)".
class SystemError : public IpcError {
 public:
  SystemError(std::string_view channel, std::string_view call, int error_number);

  [[nodiscard]] int error_number() const noexcept { return error_number_; }
  [[nodiscard]] const std::string& channel() const noexcept { return channel_; }

 private:
  std::string channel_;
  int error_number_;
};

/// The channel already has a live producer (or, for a ring, a live consumer)
/// in another process. Two producers would break the single-writer seqlock
/// and could make readers accept torn payloads, so this is refused at setup.
class ChannelConflictError : public IpcError {
 public:
  using IpcError::IpcError;
};

}  // namespace softgrasp::ipc
