#pragma once
// Every file `softgrasp` writes (solve --csv, --out; bench planner's CSVs
// and summaries in --out DIR) is checked before any work starts and
// written as a whole: a temporary file in the same directory, renamed over
// the output when complete, removed on every failure. So an output is
// either absent, the old file or the complete new one, and no temporary is
// left behind. Messages name the option and the path.

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string_view>

namespace softgrasp::cli {

/// Refuses an output path that cannot become a regular file: an existing
/// directory ("--csv /tmp: is a directory; expected a file name"), FIFO,
/// device or socket, a symbolic-link loop, or a path whose directory does
/// not exist or is not a directory. A symbolic link to a file is followed
/// (the file it names is replaced). Throws core::InputError.
void check_output_file(const std::filesystem::path& path, std::string_view option);

/// check_output_file, then `write` into a temporary sibling of `path`,
/// flushed, then renamed over `path`. The temporary is removed when `write`
/// throws (the exception goes on), the stream fails (core::SystemError:
/// disk full, I/O error) or the rename fails; a directory it may not create
/// files in is a core::InputError.
void write_output_file(const std::filesystem::path& path, std::string_view option,
                       const std::function<void(std::ostream&)>& write);

/// An output directory: an existing one, or created with its parents.
/// Anything else on the way (a file named like it or like a parent) is a
/// core::InputError naming the option.
void prepare_output_directory(const std::filesystem::path& dir, std::string_view option);

}  // namespace softgrasp::cli
