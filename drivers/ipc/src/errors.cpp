#include "softgrasp/ipc/errors.hpp"

#include <string>

#include "softgrasp/core/error.hpp"

namespace softgrasp::ipc {

SystemError::SystemError(std::string_view channel, std::string_view call, int error_number)
    : core::SystemError("ipc channel '" + std::string(channel) + "': " + std::string(call) +
                            " failed: " + core::errno_text(error_number),
                        error_number),
      channel_(channel) {}

}  // namespace softgrasp::ipc
