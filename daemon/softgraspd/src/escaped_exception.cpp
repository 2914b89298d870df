#include "escaped_exception.hpp"

#include <cstdio>
#include <exception>

#include "exit_codes.hpp"

namespace softgrasp::daemon {

int report_escaped_exception() noexcept {
  try {
    throw;
  } catch (const std::exception& e) {
    std::fputs("softgraspd: failed: ", stderr);
    std::fputs(e.what(), stderr);
    std::fputs("\n", stderr);
  } catch (...) {
    std::fputs("softgraspd: failed: unknown exception\n", stderr);
  }
  return kExitRuntimeError;
}

}  // namespace softgrasp::daemon
