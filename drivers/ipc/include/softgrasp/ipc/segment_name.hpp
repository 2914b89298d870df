#pragma once
// Naming of channel segments: "/softgrasp.<cell>.<channel>", visible as
// /dev/shm/softgrasp.<cell>.<channel> on Linux.

#include <string>
#include <string_view>

#include "softgrasp/core/error.hpp"

namespace softgrasp::ipc {

/// Builds "/softgrasp.<cell>.<channel>". cell and channel must be non-empty
/// and made of [A-Za-z0-9_-] only (the dot is the separator). Throws
/// core::InputError naming the offending part otherwise.
[[nodiscard]] std::string segment_name(std::string_view cell, std::string_view channel);

/// Checks a full POSIX shm name: a leading '/', no other '/', 2..255 chars of
/// [A-Za-z0-9._-]. Throws core::InputError.
void validate_segment_name(std::string_view name);

/// shm_unlink(name); true if a segment was removed. For tests and tooling:
/// producers replace their own segment on start, so nothing else needs it.
bool unlink_segment(const std::string& name) noexcept;

}  // namespace softgrasp::ipc
