#pragma once
// A tiny JSON writer for the CLI's --json output (no dependency): objects,
// arrays, strings (escaped), numbers (shortest round-trip; NaN/Inf → null),
// booleans; two-space indentation. Misuse (a value without a key inside an
// object, unbalanced end_*) is a programming error and asserts.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace softgrasp::cli {

/// `text` as a JSON string literal, quotes included.
[[nodiscard]] std::string json_quote(std::string_view text);
/// A JSON number (shortest round-trip form), or null if not finite.
[[nodiscard]] std::string json_number(double value);

class JsonWriter {
 public:
  JsonWriter& begin_object();
  JsonWriter& end_object();
  JsonWriter& begin_array();
  JsonWriter& end_array();
  /// The key of the next value (inside an object).
  JsonWriter& key(std::string_view name);
  JsonWriter& value(std::string_view text);
  JsonWriter& value(const char* text) { return value(std::string_view(text)); }
  JsonWriter& value(double number);
  JsonWriter& value(std::int64_t number);
  JsonWriter& value(int number) { return value(static_cast<std::int64_t>(number)); }
  JsonWriter& value(bool flag);
  JsonWriter& null();
  /// An array of numbers on one line.
  JsonWriter& numbers(std::span<const double> values);
  JsonWriter& integers(std::span<const std::int64_t> values);

  /// The document so far (complete once every object/array is closed), with
  /// a final newline.
  [[nodiscard]] std::string str() const { return out_ + "\n"; }

 private:
  void before_value();
  void raw(std::string_view text);
  struct Level {
    bool object = false;
    bool first = true;
  };
  std::vector<Level> stack_;
  std::string out_;
  bool after_key_ = false;
};

}  // namespace softgrasp::cli
