#include "libfem/errors.hpp"

#include <cstdio>
#include <cstdlib>

namespace softgrasp::fem {

void invariant_failed(const char* condition, const std::source_location& where) {
  std::fprintf(stderr, "softgrasp internal error: invariant '%s' failed at %s:%u (%s)\n", condition,
               where.file_name(), static_cast<unsigned>(where.line()), where.function_name());
  std::abort();
}

}  // namespace softgrasp::fem
