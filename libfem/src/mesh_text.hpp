#pragma once
// Private: line-oriented scanning of text mesh files (Gmsh ASCII, TetGen)
// with errors that name the file and line.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "softgrasp/core/error.hpp"

namespace softgrasp::fem::detail {

/// Reads a whole file. Throws core::InputError naming the path if it is missing, a
/// directory or unreadable. `what` describes the file ("Gmsh mesh").
[[nodiscard]] std::string read_text_file(const std::filesystem::path& path, std::string_view what);

/// Parses a whole token as a (decimal) integer / floating-point number.
/// from_chars semantics plus an optional leading '+'; no partial matches.
/// parse_real accepts "nan"/"inf" (callers check finiteness to say so).
[[nodiscard]] std::optional<std::int64_t> parse_integer(std::string_view token);
[[nodiscard]] std::optional<double> parse_real(std::string_view token);

/// Shortens a token for an error message ('abc', or the first 40 bytes...).
[[nodiscard]] std::string quote_token(std::string_view token);

/// Walks the non-blank lines of a text, splitting each into
/// whitespace-separated tokens. With a comment character, everything from it
/// to the end of the line is dropped first.
class LineScanner {
 public:
  LineScanner(std::string_view text, std::string file, char comment = '\0');

  /// Moves to the next non-blank line. False at end of file.
  bool next();
  [[nodiscard]] std::string_view line() const { return line_; }
  [[nodiscard]] std::int64_t line_number() const { return line_number_; }
  [[nodiscard]] std::span<const std::string_view> tokens() const { return tokens_; }
  [[nodiscard]] std::size_t size() const { return tokens_.size(); }
  [[nodiscard]] const std::string& file() const { return file_; }

  /// Throws core::InputError "file:line: message" for the current line.
  [[noreturn]] void fail(std::string_view message) const;
  /// Throws core::InputError "file: message" (no line).
  [[noreturn]] void fail_file(std::string_view message) const;

  /// Requires exactly `n` tokens on the current line; `what` names them.
  void expect_size(std::size_t n, std::string_view what) const;
  /// Requires at least `n` tokens on the current line.
  void expect_at_least(std::size_t n, std::string_view what) const;
  /// Token `i` as an integer / a finite real; `what` names it in the error.
  [[nodiscard]] std::int64_t integer(std::size_t i, std::string_view what) const;
  [[nodiscard]] double real(std::size_t i, std::string_view what) const;
  /// Token `i` as a count (integer >= 0 and small enough to be plausible for
  /// a file of this size, so a corrupt count cannot trigger a huge
  /// allocation).
  [[nodiscard]] std::int64_t count(std::size_t i, std::string_view what) const;

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::string file_;
  char comment_;
  std::string_view line_;
  std::int64_t line_number_ = 0;
  std::vector<std::string_view> tokens_;
};

}  // namespace softgrasp::fem::detail
