#pragma once
// Setup errors of the shared-memory channels. Only constructors (open,
// create) throw; the per-tick read/write path reports status values
// (read_status.hpp) and never throws. A bad setting (segment name, group,
// ring capacity) is a core::InputError naming the channel and the setting.

#include <string>
#include <string_view>

#include "softgrasp/core/error.hpp"

namespace softgrasp::ipc {

/// An OS call failed while setting a channel up (shm_open, ftruncate, mmap,
/// fchown, ...). The message names the channel, the call and the errno text,
/// e.g. "ipc channel '/softgrasp.cell1.arm_state': shm_open(O_RDONLY) failed:
/// Permission denied (errno 13)".
class SystemError : public core::SystemError {
 public:
  SystemError(std::string_view channel, std::string_view call, int error_number);

  [[nodiscard]] const std::string& channel() const noexcept { return channel_; }

 private:
  std::string channel_;
};

/// The channel already has a live producer (or, for a ring, a live consumer)
/// in another process, or its name is taken by a file that is not a segment
/// (a directory, a symbolic link, a FIFO). Two producers would break the
/// single-writer seqlock and could make readers accept torn payloads, and a
/// foreign file is not ours to remove, so both are refused at setup; a
/// restart cannot fix either (softgraspd exits kExitSetupConflict).
class ChannelConflictError : public core::SystemError {
 public:
  using core::SystemError::SystemError;
};

}  // namespace softgrasp::ipc
