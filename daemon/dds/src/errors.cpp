#include "softgrasp/dds/errors.hpp"

#include <fmt/format.h>

#include "softgrasp/core/error.hpp"

namespace softgrasp::dds {

std::string retcode_text(dds_return_t code) {
  const char* text = dds_strretcode(code);
  return text != nullptr ? std::string(text) : fmt::format("return code {}", code);
}

DdsError::DdsError(std::string_view call, std::string_view subject, dds_return_t code)
    : core::SystemError(
          fmt::format("DDS: {} failed for {}: {} ({})", call, subject, retcode_text(code), code), code) {}

dds_return_t check(dds_return_t code, std::string_view call, std::string_view subject) {
  if (code < 0) throw DdsError(call, subject, code);
  return code;
}

}  // namespace softgrasp::dds
