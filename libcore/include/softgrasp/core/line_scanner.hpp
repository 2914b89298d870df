#pragma once
// Walks the lines of a text file with line numbers for messages, splitting
// each line into tokens: the one scanner behind the mesh (Gmsh, TetGen),
// point-cloud (PLY, PCD, XYZ headers and text bodies), key-point CSV,
// CalculiX result and bench CSV readers.
//
// Errors are core::InputError "<file>:<line>: <message>", or
// "<file>: <message>" for the file as a whole.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace softgrasp::core {

/// How a line is split into tokens.
enum class Fields : std::uint8_t {
  /// Runs of spaces and tabs separate tokens (Gmsh, TetGen, PLY, PCD).
  kWhitespace,
  /// Commas separate fields, each trimmed; empty fields are kept, so "1,,2"
  /// has three (CSV).
  kCommas,
  /// Spaces, tabs or a comma separate tokens; an empty field between two
  /// commas (or before a leading / after a trailing one) is kept (XYZ).
  kWhitespaceOrCommas,
};

struct ScanOptions {
  /// From this character to the end of the line is dropped ('\0': none).
  char comment = '\0';
  Fields fields = Fields::kWhitespace;
};

class LineScanner {
 public:
  /// `text` must outlive the scanner; `file` names it in messages.
  LineScanner(std::string_view text, std::string file, ScanOptions options = {});

  /// Moves to the next line that has a token (blank and comment-only lines
  /// are skipped). False at the end of the text.
  bool next();

  /// The current line without its terminator ("\n" or "\r\n") and comment.
  [[nodiscard]] std::string_view line() const { return line_; }
  /// 1-based number of the current line.
  [[nodiscard]] std::int64_t line_number() const { return line_number_; }
  [[nodiscard]] std::span<const std::string_view> tokens() const { return tokens_; }
  [[nodiscard]] std::size_t size() const { return tokens_.size(); }
  [[nodiscard]] const std::string& file() const { return file_; }
  /// Byte offset just past the current line's terminator: where a binary
  /// body starts after a text header.
  [[nodiscard]] std::size_t offset() const { return pos_; }

  /// "file:line" of the current line, for messages the caller throws itself.
  [[nodiscard]] std::string where() const;
  /// Throws core::InputError "file:line: message" for the current line.
  [[noreturn]] void fail(std::string_view message) const;
  /// The same for an earlier line (e.g. the header line a later check refers to).
  [[noreturn]] void fail_at(std::int64_t line, std::string_view message) const;
  /// Throws core::InputError "file: message" (no line).
  [[noreturn]] void fail_file(std::string_view message) const;

  /// Requires exactly / at least `n` tokens on the current line; `what` names them.
  void expect_size(std::size_t n, std::string_view what) const;
  void expect_at_least(std::size_t n, std::string_view what) const;
  /// Token `i` as an integer / a finite real; `what` names it in the error.
  [[nodiscard]] std::int64_t integer(std::size_t i, std::string_view what) const;
  [[nodiscard]] double real(std::size_t i, std::string_view what) const;
  /// Token `i` as a count of entries that follow: an integer >= 0 such that
  /// `count` entries of at least `min_entry_bytes` each fit in the text after
  /// the current line, so that a corrupt count cannot make a reader allocate
  /// (reserve) more than the file can hold. A text line of k values is at
  /// least 2k bytes (each value and its separator).
  [[nodiscard]] std::int64_t count(std::size_t i, std::string_view what,
                                   std::size_t min_entry_bytes = 1) const;
  /// Token `i` as a count of values that follow it on the current line: an
  /// integer >= 0 and no more than the tokens after it.
  [[nodiscard]] std::int64_t count_on_line(std::size_t i, std::string_view what) const;
  /// Bytes of the text after the current line.
  [[nodiscard]] std::size_t remaining() const { return text_.size() - pos_; }

 private:
  void split(std::string_view line);

  std::string_view text_;
  std::size_t pos_ = 0;
  std::string file_;
  ScanOptions options_;
  std::string_view line_;
  std::int64_t line_number_ = 0;
  std::vector<std::string_view> tokens_;
};

}  // namespace softgrasp::core
