#pragma once
// The range of a numeric command-line value, and the one parser every
// numeric option (and the numbers inside --load) goes through: strict
// syntax (the whole token, no NaN or infinity, no silent wrap of a negative
// into an unsigned), then the range, with one message form:
//   "expected a number of seconds in (0, 3600], got nan".
// main.cpp adds the option name in front ("--timeout: ..."); the ranges
// themselves are in option_ranges.hpp. No CLI11 here.

#include <cstdint>
#include <expected>
#include <string>
#include <string_view>

namespace softgrasp::cli {

/// Which ends of [lo, hi] belong to the range.
enum class Ends : std::uint8_t {
  kClosed,   ///< [lo, hi]
  kOpenLow,  ///< (lo, hi]: lo itself is excluded (a timeout of 0, a factor of 0)
};

/// The values a numeric option accepts. `what` names the quantity with its
/// unit as the message says it: "a number of seconds", "a count of load
/// steps", "a force in N".
template <typename T>
struct Range {
  std::string_view what;
  T lo;
  T hi;
  Ends ends = Ends::kClosed;
};

/// "[0, 1000]", "(0, 3600]": the range as the help and the messages show it.
template <typename T>
[[nodiscard]] std::string range_text(const Range<T>& range);

/// Whether `value` is in the range (NaN never is).
template <typename T>
[[nodiscard]] bool in_range(const Range<T>& range, T value);

/// The token as a T in the range; else the message "expected <what> in
/// <range>, got <token>" (the token quoted and escaped when it is not a
/// number at all: "got 'abc'").
template <typename T>
[[nodiscard]] std::expected<T, std::string> parse_in_range(std::string_view token, const Range<T>& range);

/// The value as the help shows a default ("5", "0.16", "1").
template <typename T>
[[nodiscard]] std::string number_text(T value);

extern template std::string range_text(const Range<int>&);
extern template std::string range_text(const Range<std::uint32_t>&);
extern template std::string range_text(const Range<std::uint64_t>&);
extern template std::string range_text(const Range<double>&);
extern template bool in_range(const Range<int>&, int);
extern template bool in_range(const Range<std::uint32_t>&, std::uint32_t);
extern template bool in_range(const Range<std::uint64_t>&, std::uint64_t);
extern template bool in_range(const Range<double>&, double);
extern template std::expected<int, std::string> parse_in_range(std::string_view, const Range<int>&);
extern template std::expected<std::uint32_t, std::string> parse_in_range(std::string_view,
                                                                         const Range<std::uint32_t>&);
extern template std::expected<std::uint64_t, std::string> parse_in_range(std::string_view,
                                                                         const Range<std::uint64_t>&);
extern template std::expected<double, std::string> parse_in_range(std::string_view, const Range<double>&);
extern template std::string number_text(int);
extern template std::string number_text(std::uint32_t);
extern template std::string number_text(std::uint64_t);
extern template std::string number_text(double);

}  // namespace softgrasp::cli
