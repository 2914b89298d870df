#pragma once
// Setup errors of the DDS layer, as typed exceptions (setup only: the
// publisher and command threads report write/take failures as counters).

#include <dds/dds.h>

#include <string>
#include <string_view>

#include "softgrasp/core/error.hpp"

namespace softgrasp::dds {

/// A DDS call failed during setup. what() names the call, the topic (or
/// entity) and Cyclone's text for the return code (dds_strretcode). An
/// invalid Cyclone configuration is a core::InputError instead.
class DdsError : public core::SystemError {
 public:
  DdsError(std::string_view call, std::string_view subject, dds_return_t code);
  [[nodiscard]] dds_return_t code() const noexcept { return static_cast<dds_return_t>(error_number()); }
};

/// Cyclone's text for a return code ("Timeout", "Bad parameter", ...).
[[nodiscard]] std::string retcode_text(dds_return_t code);

/// Throws DdsError if `code` is negative; returns it otherwise.
dds_return_t check(dds_return_t code, std::string_view call, std::string_view subject);

}  // namespace softgrasp::dds
