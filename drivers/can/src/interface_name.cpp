#include "interface_name.hpp"

#include <net/if.h>

#include <string>

#include "softgrasp/core/error.hpp"
#include "softgrasp/core/text.hpp"

namespace softgrasp::can::detail {

void check_interface_name(std::string_view name) {
  if (name.empty()) throw core::InputError("CAN interface name is empty: expected e.g. can0 or vcan0");
  if (name.size() > IFNAMSIZ - 1) {
    throw core::InputError("CAN interface name " + core::quote_token(name) + " has " +
                           std::to_string(name.size()) + " characters, more than the " +
                           std::to_string(IFNAMSIZ - 1) + " an interface name may have");
  }
  const bool printable = core::is_printable(name);
  if (!printable || name == "." || name == ".." || name.find_first_of("/: \t") != std::string_view::npos) {
    throw core::InputError("CAN interface name " + core::quote_token(name) +
                           " is not an interface name (no '/', ':' or white space; e.g. can0)");
  }
}

}  // namespace softgrasp::can::detail
