#include "softgrasp/core/error.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace softgrasp::core {

std::string errno_text(int error_number) {
  return std::string(std::strerror(error_number)) + " (errno " + std::to_string(error_number) + ")";
}

void invariant_failed(const char* condition, const std::source_location& where) noexcept {
  std::fprintf(stderr, "softgrasp internal error: invariant '%s' failed at %s:%u (%s)\n", condition,
               where.file_name(), static_cast<unsigned>(where.line()), where.function_name());
  std::abort();
}

}  // namespace softgrasp::core
