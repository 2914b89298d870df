#include <fmt/format.h>

#include <cstdio>
#include <exception>
#include <filesystem>

#include "commands.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::cli {

int report_exception(std::string_view command) noexcept {
  try {
    throw;
  } catch (const core::InputError& e) {
    fmt::print(stderr, "softgrasp {}: {}\n", command, e.what());
    return kExitInput;
  } catch (const std::filesystem::filesystem_error& e) {
    fmt::print(stderr, "softgrasp {}: {}\n", command, e.what());
    return kExitInput;
  } catch (const std::exception& e) {  // core::SystemError, and anything unforeseen
    fmt::print(stderr, "softgrasp {}: failed: {}\n", command, e.what());
    return kExitFailed;
  } catch (...) {
    fmt::print(stderr, "softgrasp {}: failed: unknown error\n", command);
    return kExitFailed;
  }
}

}  // namespace softgrasp::cli
