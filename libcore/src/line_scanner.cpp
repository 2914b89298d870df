#include "softgrasp/core/line_scanner.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "softgrasp/core/error.hpp"
#include "softgrasp/core/text.hpp"

namespace softgrasp::core {
namespace {

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

std::string str(std::string_view s) { return std::string(s); }

}  // namespace

LineScanner::LineScanner(std::string_view text, std::string file, ScanOptions options)
    : text_(text), file_(std::move(file)), options_(options) {}

bool LineScanner::next() {
  while (pos_ < text_.size()) {
    const std::size_t end = text_.find('\n', pos_);
    const std::size_t stop = end == std::string_view::npos ? text_.size() : end;
    std::string_view line = text_.substr(pos_, stop - pos_);
    pos_ = stop == text_.size() ? stop : stop + 1;
    ++line_number_;
    if (options_.comment != '\0') {
      const std::size_t c = line.find(options_.comment);
      if (c != std::string_view::npos) line = line.substr(0, c);
    }
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    split(line);
    if (!tokens_.empty()) {
      line_ = line;
      return true;
    }
  }
  tokens_.clear();
  line_ = {};
  return false;
}

void LineScanner::split(std::string_view line) {
  tokens_.clear();
  if (trim(line).empty()) return;
  if (options_.fields == Fields::kCommas) {
    std::size_t start = 0;
    for (;;) {
      const std::size_t comma = line.find(',', start);
      tokens_.push_back(trim(line.substr(start, comma == std::string_view::npos ? comma : comma - start)));
      if (comma == std::string_view::npos) return;
      start = comma + 1;
    }
  }
  const bool commas = options_.fields == Fields::kWhitespaceOrCommas;
  bool after_comma = false;
  std::size_t i = 0;
  while (i < line.size()) {
    const char c = line[i];
    if (is_blank(c)) {
      ++i;
      continue;
    }
    if (commas && c == ',') {
      if (after_comma || tokens_.empty()) tokens_.emplace_back();  // ",," or a leading ','
      after_comma = true;
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < line.size() && !is_blank(line[j]) && !(commas && line[j] == ',')) ++j;
    tokens_.push_back(line.substr(i, j - i));
    after_comma = false;
    i = j;
  }
  if (after_comma) tokens_.emplace_back();  // a trailing ','
}

std::string LineScanner::where() const { return file_ + ":" + std::to_string(line_number_); }

void LineScanner::fail(std::string_view message) const { fail_at(line_number_, message); }

void LineScanner::fail_at(std::int64_t line, std::string_view message) const {
  throw InputError(file_ + ":" + std::to_string(line) + ": " + str(message));
}

void LineScanner::fail_file(std::string_view message) const { throw InputError(file_ + ": " + str(message)); }

void LineScanner::expect_size(std::size_t n, std::string_view what) const {
  if (tokens_.size() != n) {
    fail("expected " + std::to_string(n) + " values (" + str(what) + "), found " +
         std::to_string(tokens_.size()));
  }
}

void LineScanner::expect_at_least(std::size_t n, std::string_view what) const {
  if (tokens_.size() < n) {
    fail("expected at least " + std::to_string(n) + " values (" + str(what) + "), found " +
         std::to_string(tokens_.size()));
  }
}

std::int64_t LineScanner::integer(std::size_t i, std::string_view what) const {
  if (i >= tokens_.size()) fail("missing " + str(what));
  const auto value = parse_integer(tokens_[i]);
  if (!value) fail("expected " + str(what) + " (an integer), found " + quote_token(tokens_[i]));
  return *value;
}

double LineScanner::real(std::size_t i, std::string_view what) const {
  if (i >= tokens_.size()) fail("missing " + str(what));
  const auto value = parse_real(tokens_[i]);
  if (!value) fail("expected " + str(what) + " (a number), found " + quote_token(tokens_[i]));
  if (!std::isfinite(*value)) fail(str(what) + " is not finite (" + quote_token(tokens_[i]) + ")");
  return *value;
}

std::int64_t LineScanner::count(std::size_t i, std::string_view what, std::size_t min_entry_bytes) const {
  const std::int64_t n = integer(i, what);
  if (n < 0) fail(str(what) + " is negative (" + std::to_string(n) + ")");
  const std::size_t per_entry = std::max<std::size_t>(min_entry_bytes, 1);
  if (static_cast<std::uint64_t>(n) > remaining() / per_entry) {
    fail(str(what) + " is " + std::to_string(n) + ", more than the " + std::to_string(remaining()) +
         " bytes after this line can hold (" +
         (per_entry > 1 ? "at least " + std::to_string(per_entry) + " bytes each; " : std::string()) +
         "wrong count or truncated file)");
  }
  return n;
}

std::int64_t LineScanner::count_on_line(std::size_t i, std::string_view what) const {
  const std::int64_t n = integer(i, what);
  if (n < 0) fail(str(what) + " is negative (" + std::to_string(n) + ")");
  const std::size_t after = tokens_.size() - i - 1;
  if (static_cast<std::uint64_t>(n) > after) {
    fail(str(what) + " is " + std::to_string(n) + ", but only " + std::to_string(after) +
         " values follow on the line");
  }
  return n;
}

}  // namespace softgrasp::core
