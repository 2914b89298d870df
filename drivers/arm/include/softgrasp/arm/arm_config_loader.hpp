#pragma once
// Reads and validates an arm config (docs/arm.md, "Configuration"). Every
// error is a core::InputError naming the file, the key path and what was
// expected ("arm.yaml: joints[2].limits.lower_rad: expected a number in
// [-6.28319, 6.28319] rad, got 9 (line 31)"); nothing is opened or sent on
// the bus before the whole file has been checked.

#include <filesystem>
#include <string_view>

#include "softgrasp/arm/arm_config.hpp"

namespace softgrasp::arm {

[[nodiscard]] ArmConfig load_arm_config(const std::filesystem::path& path);
/// The same from text; `path` names it in messages and gives the default name.
[[nodiscard]] ArmConfig parse_arm_config(std::string_view yaml_text, const std::filesystem::path& path);

}  // namespace softgrasp::arm
