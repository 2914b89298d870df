#include "json_writer.hpp"

#include <fmt/format.h>

#include <cassert>
#include <cmath>

namespace softgrasp::cli {

std::string json_quote(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 2);
  out.push_back('"');
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\f':
        out += "\\f";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20) {
          out += fmt::format("\\u{:04x}", static_cast<unsigned>(c));
        } else {
          out.push_back(ch);
        }
    }
  }
  out.push_back('"');
  return out;
}

std::string json_number(double value) {
  if (!std::isfinite(value)) return "null";
  return fmt::format("{}", value);
}

void JsonWriter::before_value() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (stack_.empty()) return;
  assert(!stack_.back().object && "a value inside an object needs a key");
  if (!stack_.back().first) out_ += ",";
  stack_.back().first = false;
  out_ += "\n" + std::string(2 * stack_.size(), ' ');
}

void JsonWriter::raw(std::string_view text) {
  before_value();
  out_ += text;
}

JsonWriter& JsonWriter::begin_object() {
  raw("{");
  stack_.push_back({true, true});
  return *this;
}

JsonWriter& JsonWriter::end_object() {
  assert(!stack_.empty() && stack_.back().object);
  const bool empty = stack_.back().first;
  stack_.pop_back();
  if (!empty) out_ += "\n" + std::string(2 * stack_.size(), ' ');
  out_ += "}";
  return *this;
}

JsonWriter& JsonWriter::begin_array() {
  raw("[");
  stack_.push_back({false, true});
  return *this;
}

JsonWriter& JsonWriter::end_array() {
  assert(!stack_.empty() && !stack_.back().object);
  const bool empty = stack_.back().first;
  stack_.pop_back();
  if (!empty) out_ += "\n" + std::string(2 * stack_.size(), ' ');
  out_ += "]";
  return *this;
}

JsonWriter& JsonWriter::key(std::string_view name) {
  assert(!stack_.empty() && stack_.back().object && !after_key_);
  if (!stack_.back().first) out_ += ",";
  stack_.back().first = false;
  out_ += "\n" + std::string(2 * stack_.size(), ' ') + json_quote(name) + ": ";
  after_key_ = true;
  return *this;
}

JsonWriter& JsonWriter::value(std::string_view text) {
  raw(json_quote(text));
  return *this;
}

JsonWriter& JsonWriter::value(double number) {
  raw(json_number(number));
  return *this;
}

JsonWriter& JsonWriter::value(std::int64_t number) {
  raw(fmt::format("{}", number));
  return *this;
}

JsonWriter& JsonWriter::value(bool flag) {
  raw(flag ? "true" : "false");
  return *this;
}

JsonWriter& JsonWriter::null() {
  raw("null");
  return *this;
}

JsonWriter& JsonWriter::numbers(std::span<const double> values) {
  std::string s = "[";
  for (std::size_t i = 0; i < values.size(); ++i) s += (i ? ", " : "") + json_number(values[i]);
  raw(s + "]");
  return *this;
}

JsonWriter& JsonWriter::integers(std::span<const std::int64_t> values) {
  std::string s = "[";
  for (std::size_t i = 0; i < values.size(); ++i) s += fmt::format("{}{}", i ? ", " : "", values[i]);
  raw(s + "]");
  return *this;
}

}  // namespace softgrasp::cli
