#include "softgrasp/dds/sample_text.hpp"

#include <unistd.h>

#include <array>

namespace softgrasp::dds {

namespace {
template <std::size_t N>
std::string_view pick(const std::array<std::string_view, N>& names, std::size_t i) noexcept {
  return i < N ? names[i] : std::string_view{"?"};
}
}  // namespace

std::string_view mode_name(messages::Mode m) noexcept {
  static constexpr std::array<std::string_view, 8> kNames = {
      "idle", "planned", "approaching", "manipulating", "converged", "stalled", "paused", "fault"};
  return pick(kNames, static_cast<std::size_t>(m));
}

std::string_view health_name(messages::HealthState s) noexcept {
  static constexpr std::array<std::string_view, 4> kNames = {"OK", "WARNING", "ERROR", "STALE"};
  return pick(kNames, static_cast<std::size_t>(s));
}

std::string_view command_name(messages::CommandKind k) noexcept {
  return pick(messages::kCommandKindNames, static_cast<std::size_t>(k));
}

std::uint64_t new_request_id() noexcept {
  const auto tick = static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
  return (static_cast<std::uint64_t>(::getpid()) << 40) ^ (tick & ((std::uint64_t{1} << 40) - 1));
}

}  // namespace softgrasp::dds
