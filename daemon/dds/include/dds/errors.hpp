#pragma once
// Setup errors of the DDS layer, as typed exceptions (setup only: the
// publisher and command threads report write/take failures as counters).

#include <dds/dds.h>

#include <stdexcept>
#include <string>
#include <string_view>

namespace softgrasp::dds {

/// A DDS call failed during setup. what() names the call, the topic (or
/// entity) and Cyclone's text for the return code (dds_strretcode).
class DdsError : public std::runtime_error {
 public:
  DdsError(std::string_view call, std::string_view subject, dds_return_t code);
  [[nodiscard]] dds_return_t code() const noexcept { return code_; }

 private:
  dds_return_t code_;
};

/// The Cyclone configuration (file or CYCLONEDDS_URI) is missing or invalid.
class DdsConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Cyclone's text for a return code ("Timeout", "Bad parameter", ...).
[[nodiscard]] std::string retcode_text(dds_return_t code);

/// Throws DdsError if `code` is negative; returns it otherwise.
dds_return_t check(dds_return_t code, std::string_view call, std::string_view subject);

}  // namespace softgrasp::dds
