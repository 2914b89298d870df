#include "ipc/errors.hpp"

#include <cstring>
#include <string>

namespace softgrasp::ipc {

namespace {
std::string system_message(std::string_view channel, std::string_view call, int error_number) {
  std::string m = "ipc channel '";
  m += channel;
  m += "': ";
  m += call;
  m += " failed: ";
  m += std::strerror(error_number);
  m += " (errno ";
  m += std::to_string(error_number);
  m += ")";
  return m;
}
}  // namespace

SystemError::SystemError(std::string_view channel, std::string_view call, int error_number)
    : IpcError(system_message(channel, call, error_number)), channel_(channel), error_number_(error_number) {}

}  // namespace softgrasp::ipc
