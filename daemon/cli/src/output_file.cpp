#include "output_file.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>
#include <system_error>

#include "softgrasp/core/error.hpp"

namespace softgrasp::cli {
namespace fs = std::filesystem;
namespace {

/// What a path that is not a regular file or a directory is, for a message.
std::string_view kind_of(fs::file_type type) {
  switch (type) {
    case fs::file_type::regular:
      return "a file";
    case fs::file_type::directory:
      return "a directory";
    case fs::file_type::fifo:
      return "a FIFO";
    case fs::file_type::block:
    case fs::file_type::character:
      return "a device";
    case fs::file_type::socket:
      return "a socket";
    default:
      return "not a regular file";
  }
}

[[noreturn]] void refuse(std::string_view option, const fs::path& path, std::string_view why) {
  throw core::InputError(fmt::format("{} {}: {}", option, path.string(), why));
}

/// The file an output path names: the path itself, or the file a symbolic
/// link to it leads to (a link loop is refused).
fs::path resolved(const fs::path& path, std::string_view option) {
  std::error_code ec;
  if (!fs::is_symlink(fs::symlink_status(path, ec))) return path;
  fs::path target = fs::weakly_canonical(path, ec);
  if (ec) refuse(option, path, fmt::format("cannot follow the symbolic link: {}", ec.message()));
  return target;
}

/// The directory an output file goes into ("." for a bare name).
fs::path directory_of(const fs::path& file) {
  const fs::path dir = file.parent_path();
  return dir.empty() ? fs::path(".") : dir;
}

/// Refuses a directory this process may not create files in (the
/// temporary of an output goes there), before any work is done.
void require_writable(const fs::path& dir, std::string_view option, const fs::path& path) {
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    refuse(option, path, fmt::format("cannot create files in {}: {}", dir.string(), std::strerror(errno)));
  }
}

/// Removes the temporary file unless the output was committed.
class Temporary {
 public:
  explicit Temporary(fs::path path) : path_(std::move(path)) {}
  Temporary(const Temporary&) = delete;
  Temporary& operator=(const Temporary&) = delete;
  ~Temporary() {
    if (!committed_) {
      std::error_code ignored;
      fs::remove(path_, ignored);
    }
  }
  [[nodiscard]] const fs::path& path() const { return path_; }
  void commit() { committed_ = true; }

 private:
  fs::path path_;
  bool committed_ = false;
};

}  // namespace

void check_output_file(const fs::path& path, std::string_view option) {
  if (path.empty()) throw core::InputError(fmt::format("{}: expected a file name, got ''", option));
  const fs::path file = resolved(path, option);
  std::error_code ec;
  const fs::file_status status = fs::status(file, ec);
  if (fs::exists(status)) {
    if (fs::is_directory(status)) refuse(option, path, "is a directory; expected a file name");
    if (!fs::is_regular_file(status)) {
      refuse(option, path, fmt::format("is {}, not a regular file", kind_of(status.type())));
    }
    require_writable(directory_of(file), option, path);
    return;
  }
  if (file.filename().empty()) refuse(option, path, "expected a file name, not a directory");
  const fs::path dir = directory_of(file);
  const fs::file_status dir_status = fs::status(dir, ec);
  if (!fs::exists(dir_status))
    refuse(option, path, fmt::format("the directory {} does not exist", dir.string()));
  if (!fs::is_directory(dir_status)) refuse(option, path, fmt::format("{} is not a directory", dir.string()));
  require_writable(dir, option, path);
}

void write_output_file(const fs::path& path, std::string_view option,
                       const std::function<void(std::ostream&)>& write) {
  check_output_file(path, option);
  const fs::path file = resolved(path, option);
  static unsigned counter = 0;
  Temporary tmp(directory_of(file) /
                fmt::format(".{}.{}.{}.tmp", file.filename().string(), ::getpid(), counter++));
  {
    std::ofstream out(tmp.path(), std::ios::binary | std::ios::trunc);
    if (!out) {
      refuse(
          option, path,
          fmt::format("cannot create a file in {}: {}", directory_of(file).string(), std::strerror(errno)));
    }
    write(out);
    out.flush();
    if (!out) {
      throw core::SystemError(
          fmt::format("{} {}: writing failed: {}", option, path.string(), std::strerror(errno)), errno);
    }
  }
  std::error_code ec;
  fs::rename(tmp.path(), file, ec);
  if (ec) {
    throw core::SystemError(fmt::format("{} {}: cannot replace it: {}", option, path.string(), ec.message()),
                            ec.value());
  }
  tmp.commit();
}

void prepare_output_directory(const fs::path& dir, std::string_view option) {
  if (dir.empty()) throw core::InputError(fmt::format("{}: expected a directory, got ''", option));
  std::error_code ec;
  const fs::file_status status = fs::status(dir, ec);
  if (fs::exists(status)) {
    if (!fs::is_directory(status)) {
      refuse(option, dir, fmt::format("is {}; expected a directory", kind_of(status.type())));
    }
    require_writable(dir, option, dir);
    return;
  }
  fs::create_directories(dir, ec);
  if (ec) refuse(option, dir, fmt::format("cannot create the directory: {}", ec.message()));
}

}  // namespace softgrasp::cli
