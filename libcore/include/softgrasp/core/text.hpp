#pragma once
// Reading the files softgrasp takes in (meshes, clouds, key points,
// CalculiX results, bench CSVs) and the strict token parsing their readers
// share. Messages name the file; tokens quoted in messages have raw bytes
// escaped, so a binary file never puts control bytes into a message.

#include <cstddef>
#include <cstdint>
#include <expected>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace softgrasp::core {

/// Why `path`, after following symbolic links, is not a regular file:
/// "no such file", "too many levels of symbolic links", "it is a directory",
/// "it is a FIFO (named pipe), not a regular file", "it is a character
/// device (/dev/zero), not a regular file", ... (naming the target of a
/// symbolic link); nullopt for a regular file. Never opens the path.
[[nodiscard]] std::optional<std::string> not_a_regular_file(const std::filesystem::path& path);

/// The bytes of a file, or why it cannot be read as the message
/// "<path>: cannot open <what>: no such file" ("too many levels of symbolic
/// links", the OS's reason), "<path>: cannot read <what>: it is a directory"
/// (a FIFO, a character device, ...: only regular files are read), "...: it
/// is N bytes, more than the M bytes a <what> may have", or "error while
/// reading <what>". `what` names the kind of file ("Gmsh mesh", "scene
/// file"); `max_bytes` is the largest file its reader can use (each reader
/// states its limit and why; docs/reliability.md lists them).
///
/// Never blocks: the path is checked to be a regular file before it is
/// opened, and it is opened with O_NONBLOCK (so a path swapped for a FIFO in
/// between is refused, not waited on), and never reads more than max_bytes
/// + 1 bytes (a file growing while it is read is refused too).
[[nodiscard]] std::expected<std::string, std::string> try_read_file(const std::filesystem::path& path,
                                                                    std::string_view what,
                                                                    std::size_t max_bytes);

/// try_read_file, throwing core::InputError with that message, or
/// core::SystemError when the system failed under a good path (out of file
/// descriptors or memory, an I/O error).
[[nodiscard]] std::string read_file(const std::filesystem::path& path, std::string_view what,
                                    std::size_t max_bytes);

/// 1 MiB, for size limits.
inline constexpr std::size_t kMiB = std::size_t{1} << 20;

/// "512 bytes", or "268435456 bytes (256 MiB)" from 1 MiB on: a size for messages.
[[nodiscard]] std::string bytes_text(std::uintmax_t bytes);

/// The whole token as a decimal integer / a floating-point number
/// (std::from_chars, plus an optional leading '+'); nullopt for anything
/// else, a partial match or an out-of-range value. parse_real accepts "nan"
/// and "inf" (callers that need finite values say so in their message).
[[nodiscard]] std::optional<std::int64_t> parse_integer(std::string_view token);
[[nodiscard]] std::optional<double> parse_real(std::string_view token);

/// A token for a message: 'abc', the first 40 bytes then "...", bytes outside
/// printable ASCII as \xNN.
[[nodiscard]] std::string quote_token(std::string_view token);

/// `text` with every byte outside printable ASCII as \xNN (for text from
/// input, or from a library that may echo input, such as yaml-cpp's messages).
[[nodiscard]] std::string escaped(std::string_view text);

/// True if `text` is printable ASCII only (nothing escaped() would change).
[[nodiscard]] bool is_printable(std::string_view text);

/// A name from a file for a message: as it is when it is a non-empty run of
/// printable ASCII, else quote_token(name) ('\x1b[2Jkey').
[[nodiscard]] std::string name_text(std::string_view name);

/// `s` without leading and trailing white space (space, \t, \r, \n, \f, \v).
[[nodiscard]] std::string_view trim(std::string_view s);

/// ASCII lower case.
[[nodiscard]] std::string to_lower(std::string_view s);

}  // namespace softgrasp::core
