#pragma once
// The one check of a SocketCAN interface name, for the channel and the link.

#include <string_view>

namespace softgrasp::can::detail {

/// Throws core::InputError unless `name` can name a network interface:
/// non-empty, at most IFNAMSIZ - 1 bytes, printable, no '/', ':' or white
/// space (the kernel's dev_valid_name), not "." or "..".
void check_interface_name(std::string_view name);

}  // namespace softgrasp::can::detail
