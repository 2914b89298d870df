#pragma once
// Reading the files softgrasp takes in (meshes, clouds, key points,
// CalculiX results, bench CSVs) and the strict token parsing their readers
// share. Messages name the file; tokens quoted in messages have raw bytes
// escaped, so a binary file never puts control bytes into a message.

#include <cstdint>
#include <expected>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace softgrasp::core {

/// The bytes of a file, or why it cannot be read as the message
/// "<path>: cannot open <what>: no such file" (or "cannot read <what>: it is
/// a directory", the OS's reason, "error while reading <what>"). `what`
/// names the kind of file ("Gmsh mesh", "scene file").
[[nodiscard]] std::expected<std::string, std::string> try_read_file(const std::filesystem::path& path,
                                                                    std::string_view what);

/// try_read_file, throwing core::InputError with that message.
[[nodiscard]] std::string read_file(const std::filesystem::path& path, std::string_view what);

/// The whole token as a decimal integer / a floating-point number
/// (std::from_chars, plus an optional leading '+'); nullopt for anything
/// else, a partial match or an out-of-range value. parse_real accepts "nan"
/// and "inf" (callers that need finite values say so in their message).
[[nodiscard]] std::optional<std::int64_t> parse_integer(std::string_view token);
[[nodiscard]] std::optional<double> parse_real(std::string_view token);

/// A token for a message: 'abc', the first 40 bytes then "...", bytes outside
/// printable ASCII as \xNN.
[[nodiscard]] std::string quote_token(std::string_view token);

/// `s` without leading and trailing white space (space, \t, \r, \n, \f, \v).
[[nodiscard]] std::string_view trim(std::string_view s);

/// ASCII lower case.
[[nodiscard]] std::string to_lower(std::string_view s);

}  // namespace softgrasp::core
