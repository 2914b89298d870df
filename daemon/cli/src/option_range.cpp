#include "option_range.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <concepts>
#include <system_error>
#include <type_traits>

#include "softgrasp/core/text.hpp"

namespace softgrasp::cli {
namespace {

/// The token as a T: the value, or whether it is a number at all (so that
/// "-1" for a count and "2.5" for a whole number are shown as numbers, and
/// "abc" quoted).
enum class Syntax : std::uint8_t { kValue, kOtherNumber, kNotANumber };

template <typename T>
Syntax parse_token(std::string_view token, T& out) {
  std::string_view t = token;
  if (t.size() > 1 && t.front() == '+' && t[1] != '-' && t[1] != '+') t.remove_prefix(1);
  const char* end = t.data() + t.size();
  const auto [ptr, ec] = std::from_chars(t.data(), end, out);
  if (ptr == end && ec == std::errc()) return Syntax::kValue;
  if (ptr == end && ec == std::errc::result_out_of_range) return Syntax::kOtherNumber;
  double real = 0.0;
  const auto [rptr, rec] = std::from_chars(t.data(), end, real);
  if (rptr == end && (rec == std::errc() || rec == std::errc::result_out_of_range))
    return Syntax::kOtherNumber;
  return Syntax::kNotANumber;
}

}  // namespace

template <typename T>
std::string number_text(T value) {
  return fmt::format("{}", value);
}

template <typename T>
std::string range_text(const Range<T>& range) {
  return fmt::format("{}{}, {}]", range.ends == Ends::kOpenLow ? "(" : "[", number_text(range.lo),
                     number_text(range.hi));
}

template <typename T>
bool in_range(const Range<T>& range, T value) {
  if constexpr (std::floating_point<T>) {
    if (!std::isfinite(value)) return false;
  }
  const bool above_lo = range.ends == Ends::kOpenLow ? value > range.lo : value >= range.lo;
  return above_lo && value <= range.hi;
}

template <typename T>
std::expected<T, std::string> parse_in_range(std::string_view token, const Range<T>& range) {
  T value{};
  const Syntax syntax = parse_token(token, value);
  if (syntax == Syntax::kValue && in_range(range, value)) return value;
  // A number is shown as typed (a long one cut and escaped), anything else quoted.
  const std::string shown =
      syntax != Syntax::kNotANumber && token.size() <= 40 ? std::string(token) : core::quote_token(token);
  return std::unexpected(fmt::format("expected {} in {}, got {}", range.what, range_text(range), shown));
}

template std::string range_text(const Range<int>&);
template std::string range_text(const Range<std::uint32_t>&);
template std::string range_text(const Range<std::uint64_t>&);
template std::string range_text(const Range<double>&);
template bool in_range(const Range<int>&, int);
template bool in_range(const Range<std::uint32_t>&, std::uint32_t);
template bool in_range(const Range<std::uint64_t>&, std::uint64_t);
template bool in_range(const Range<double>&, double);
template std::expected<int, std::string> parse_in_range(std::string_view, const Range<int>&);
template std::expected<std::uint32_t, std::string> parse_in_range(std::string_view,
                                                                  const Range<std::uint32_t>&);
template std::expected<std::uint64_t, std::string> parse_in_range(std::string_view,
                                                                  const Range<std::uint64_t>&);
template std::expected<double, std::string> parse_in_range(std::string_view, const Range<double>&);
template std::string number_text(int);
template std::string number_text(std::uint32_t);
template std::string number_text(std::uint64_t);
template std::string number_text(double);

}  // namespace softgrasp::cli
