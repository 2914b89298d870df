#include "mesh_text.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <system_error>
#include <utility>

#include "softgrasp/core/error.hpp"

namespace softgrasp::fem::detail {

std::string read_text_file(const std::filesystem::path& path, std::string_view what) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    throw core::InputError(fmt::format("{}: cannot open {}: no such file", path.string(), what));
  }
  if (std::filesystem::is_directory(status)) {
    throw core::InputError(fmt::format("{}: cannot read {}: it is a directory", path.string(), what));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw core::InputError(fmt::format("{}: cannot open {}: {}", path.string(), what, std::strerror(errno)));
  }
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) {
    throw core::InputError(fmt::format("{}: error while reading {}", path.string(), what));
  }
  return text;
}

std::optional<std::int64_t> parse_integer(std::string_view token) {
  if (token.size() > 1 && token.front() == '+' && token[1] != '-') token.remove_prefix(1);
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

std::optional<double> parse_real(std::string_view token) {
  if (token.size() > 1 && token.front() == '+' && token[1] != '-') token.remove_prefix(1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec == std::errc::result_out_of_range) return std::nullopt;
  if (ec != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

std::string quote_token(std::string_view token) {
  std::string out;
  const std::size_t n = std::min<std::size_t>(token.size(), 40);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(token[i]);
    if (c >= 0x20 && c < 0x7f) {
      out.push_back(static_cast<char>(c));
    } else {
      out += fmt::format("\\x{:02x}", c);
    }
  }
  if (token.size() > n) out += "...";
  return "'" + out + "'";
}

LineScanner::LineScanner(std::string_view text, std::string file, char comment)
    : text_(text), file_(std::move(file)), comment_(comment) {}

bool LineScanner::next() {
  while (pos_ < text_.size()) {
    const std::size_t end = text_.find('\n', pos_);
    const std::size_t stop = end == std::string_view::npos ? text_.size() : end;
    std::string_view line = text_.substr(pos_, stop - pos_);
    pos_ = stop == text_.size() ? stop : stop + 1;
    ++line_number_;
    if (comment_ != '\0') {
      const std::size_t c = line.find(comment_);
      if (c != std::string_view::npos) line = line.substr(0, c);
    }
    tokens_.clear();
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() &&
             (line[i] == ' ' || line[i] == '\t' || line[i] == '\r' || line[i] == '\f' || line[i] == '\v')) {
        ++i;
      }
      const std::size_t start = i;
      while (i < line.size() &&
             !(line[i] == ' ' || line[i] == '\t' || line[i] == '\r' || line[i] == '\f' || line[i] == '\v')) {
        ++i;
      }
      if (i > start) tokens_.push_back(line.substr(start, i - start));
    }
    if (!tokens_.empty()) {
      line_ = line;
      return true;
    }
  }
  tokens_.clear();
  line_ = {};
  return false;
}

void LineScanner::fail(std::string_view message) const {
  throw core::InputError(fmt::format("{}:{}: {}", file_, line_number_, message));
}

void LineScanner::fail_file(std::string_view message) const {
  throw core::InputError(fmt::format("{}: {}", file_, message));
}

void LineScanner::expect_size(std::size_t n, std::string_view what) const {
  if (tokens_.size() != n) {
    fail(fmt::format("expected {} values ({}), found {}", n, what, tokens_.size()));
  }
}

void LineScanner::expect_at_least(std::size_t n, std::string_view what) const {
  if (tokens_.size() < n) {
    fail(fmt::format("expected at least {} values ({}), found {}", n, what, tokens_.size()));
  }
}

std::int64_t LineScanner::integer(std::size_t i, std::string_view what) const {
  if (i >= tokens_.size()) fail(fmt::format("missing {}", what));
  const auto value = parse_integer(tokens_[i]);
  if (!value) fail(fmt::format("expected {} (an integer), found {}", what, quote_token(tokens_[i])));
  return *value;
}

double LineScanner::real(std::size_t i, std::string_view what) const {
  if (i >= tokens_.size()) fail(fmt::format("missing {}", what));
  const auto value = parse_real(tokens_[i]);
  if (!value) fail(fmt::format("expected {} (a number), found {}", what, quote_token(tokens_[i])));
  if (!std::isfinite(*value)) fail(fmt::format("{} is not finite ({})", what, quote_token(tokens_[i])));
  return *value;
}

std::int64_t LineScanner::count(std::size_t i, std::string_view what) const {
  const std::int64_t n = integer(i, what);
  if (n < 0) fail(fmt::format("{} is negative ({})", what, n));
  if (static_cast<std::uint64_t>(n) > text_.size()) {
    fail(fmt::format("{} is {}, more than a file of {} bytes can hold (wrong count or truncated file)", what,
                     n, text_.size()));
  }
  return n;
}

}  // namespace softgrasp::fem::detail
