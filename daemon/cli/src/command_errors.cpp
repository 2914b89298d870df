#include <fmt/format.h>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <new>
#include <string>

#include "commands.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::cli {
namespace {

// "softgrasp COMMAND: " + what on stderr. Formatting may itself run out of
// memory (a long message after a std::bad_alloc): then the parts are
// written as they are, without formatting.
void print_error(std::string_view command, std::string_view kind, const char* what) noexcept {
  try {
    fmt::print(stderr, "softgrasp{}{}: {}{}\n", command.empty() ? "" : " ", command, kind, what);
  } catch (...) {
    std::fputs(command.empty() ? "softgrasp" : "softgrasp ", stderr);
    std::fwrite(command.data(), 1, command.size(), stderr);
    std::fputs(": ", stderr);
    std::fwrite(kind.data(), 1, kind.size(), stderr);
    std::fputs(what, stderr);
    std::fputs("\n", stderr);
  }
}

}  // namespace

int report_exception(std::string_view command) noexcept {
  try {
    throw;
  } catch (const core::InputError& e) {
    print_error(command, "", e.what());
    return kExitInput;
  } catch (const std::filesystem::filesystem_error& e) {
    print_error(command, "", e.what());
    return kExitInput;
  } catch (const std::bad_alloc& e) {
    print_error(command, "failed: out of memory: ", e.what());
    return kExitFailed;
  } catch (const std::exception& e) {  // core::SystemError, and anything unforeseen
    print_error(command, "failed: ", e.what());
    return kExitFailed;
  } catch (...) {
    print_error(command, "failed: ", "unknown error");
    return kExitFailed;
  }
}

}  // namespace softgrasp::cli
