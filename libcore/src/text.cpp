#include "softgrasp/core/text.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <system_error>
#include <utility>

#include "softgrasp/core/error.hpp"

namespace softgrasp::core {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

/// Drops a '+' that from_chars would reject, but not the one of "+-1".
std::string_view without_plus(std::string_view token) {
  if (token.size() > 1 && token.front() == '+' && token[1] != '-') token.remove_prefix(1);
  return token;
}

/// Why a path cannot be read: `opening` for a path that does not lead to a
/// file ("cannot open"), else for one that is no regular file ("cannot read").
struct PathProblem {
  bool opening = false;
  std::string reason;
};

/// Where a symbolic link leads, for messages ("" if `path` is none): the
/// file at the end of the chain, or with `one_level` the link's own text
/// (for a link to nothing).
std::string link_target(const std::filesystem::path& path, bool one_level) {
  std::error_code ec;
  if (!std::filesystem::is_symlink(std::filesystem::symlink_status(path, ec))) return {};
  if (!one_level) {
    const auto target = std::filesystem::canonical(path, ec);
    if (!ec) return target.string();
  }
  return std::filesystem::read_symlink(path, ec).string();
}

PathProblem open_problem(const std::filesystem::path& path, int error_number) {
  switch (error_number) {
    case ENOENT: {
      const std::string target = link_target(path, /*one_level=*/true);
      return {true, target.empty()
                        ? std::string("no such file")
                        : "no such file (a symbolic link to " + target + ", which does not exist)"};
    }
    case ELOOP:
      return {true, "too many levels of symbolic links (a symbolic link loop?)"};
    case ENOTDIR:
      return {true, "no such file (a component of the path is not a directory)"};
    case EACCES:
      return {true, "permission denied"};
    default:
      return {true, std::strerror(error_number)};
  }
}

/// nullopt for a regular file.
std::optional<PathProblem> type_problem(const std::filesystem::path& path, mode_t mode) {
  if (S_ISREG(mode)) return std::nullopt;
  std::string kind;
  if (S_ISDIR(mode)) {
    kind = "a directory";
  } else if (S_ISFIFO(mode)) {
    kind = "a FIFO (named pipe)";
  } else if (S_ISCHR(mode)) {
    kind = "a character device";
  } else if (S_ISBLK(mode)) {
    kind = "a block device";
  } else if (S_ISSOCK(mode)) {
    kind = "a socket";
  } else {
    kind = "not a regular file";
  }
  const std::string target = link_target(path, /*one_level=*/false);
  if (!target.empty()) kind += " (the symbolic link leads to " + target + ")";
  return PathProblem{false, S_ISDIR(mode) ? "it is " + kind : "it is " + kind + ", not a regular file"};
}

std::optional<PathProblem> path_problem(const std::filesystem::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return open_problem(path, errno);
  return type_problem(path, st.st_mode);
}

std::string message(const std::filesystem::path& path, std::string_view what, const PathProblem& p) {
  return path.string() + (p.opening ? ": cannot open " : ": cannot read ") + std::string(what) + ": " +
         p.reason;
}

/// Closes a file descriptor at scope exit.
class Descriptor {
 public:
  explicit Descriptor(int fd) : fd_(fd) {}
  ~Descriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  Descriptor(const Descriptor&) = delete;
  Descriptor& operator=(const Descriptor&) = delete;
  [[nodiscard]] int get() const { return fd_; }

 private:
  int fd_;
};

}  // namespace

std::optional<std::string> not_a_regular_file(const std::filesystem::path& path) {
  auto problem = path_problem(path);
  if (!problem) return std::nullopt;
  return std::move(problem->reason);
}

std::string bytes_text(std::uintmax_t bytes) {
  std::string out = std::to_string(bytes) + " bytes";
  if (bytes < kMiB) return out;
  const double mib = static_cast<double>(bytes) / static_cast<double>(kMiB);
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), " (%.4g MiB)", mib);
  return out + buffer;
}

namespace {

/// A read that failed: the message, and whether the system failed under a
/// good path (out of file descriptors or memory, an I/O error) rather than
/// the path being wrong: the first is core::SystemError, the second InputError.
struct ReadFailure {
  std::string message;
  bool system = false;
};

bool is_system_errno(int error_number) {
  return error_number == EMFILE || error_number == ENFILE || error_number == ENOMEM ||
         error_number == ENOBUFS || error_number == EIO;
}

std::expected<std::string, ReadFailure> read_bounded(const std::filesystem::path& path, std::string_view what,
                                                     std::size_t max_bytes) {
  const auto fail = [](std::string text, bool system = false) {
    return std::unexpected(ReadFailure{std::move(text), system});
  };
  // Checked before opening: opening a FIFO would wait for a writer.
  if (const auto problem = path_problem(path)) return fail(message(path, what, *problem));
  const Descriptor fd(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY));
  if (fd.get() < 0) {
    const int error_number = errno;
    return fail(message(path, what, open_problem(path, error_number)), is_system_errno(error_number));
  }
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) {
    const int error_number = errno;
    return fail(
        path.string() + ": error while reading " + std::string(what) + ": " + std::strerror(error_number),
        is_system_errno(error_number));
  }
  // The path may have been replaced between the check and the open.
  if (const auto problem = type_problem(path, st.st_mode)) return fail(message(path, what, *problem));
  const auto too_big = [&](std::uintmax_t size) {
    return fail(message(path, what,
                        {false, "it is " + bytes_text(size) + ", more than the " + bytes_text(max_bytes) +
                                    " a " + std::string(what) + " may have"}));
  };
  const auto size = static_cast<std::uintmax_t>(st.st_size);
  if (size > max_bytes) return too_big(size);
  std::string text;
  text.reserve(static_cast<std::size_t>(size));
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd.get(), buffer, sizeof(buffer));
    if (n < 0) {
      if (errno == EINTR) continue;
      const int error_number = errno;
      return fail(
          path.string() + ": error while reading " + std::string(what) + ": " + std::strerror(error_number),
          is_system_errno(error_number));
    }
    if (n == 0) break;
    if (text.size() + static_cast<std::size_t>(n) > max_bytes)
      return too_big(text.size() + static_cast<std::size_t>(n));
    text.append(buffer, static_cast<std::size_t>(n));
  }
  return text;
}

}  // namespace

std::expected<std::string, std::string> try_read_file(const std::filesystem::path& path,
                                                      std::string_view what, std::size_t max_bytes) {
  auto text = read_bounded(path, what, max_bytes);
  if (!text) return std::unexpected(std::move(text.error().message));
  return std::move(*text);
}

std::string read_file(const std::filesystem::path& path, std::string_view what, std::size_t max_bytes) {
  auto text = read_bounded(path, what, max_bytes);
  if (!text) {
    if (text.error().system) throw SystemError(text.error().message);
    throw InputError(text.error().message);
  }
  return std::move(*text);
}

std::optional<std::int64_t> parse_integer(std::string_view token) {
  token = without_plus(token);
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

std::optional<double> parse_real(std::string_view token) {
  token = without_plus(token);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

std::string escaped(std::string_view text) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c >= 0x20 && c < 0x7f) {
      out.push_back(ch);
    } else {
      out += "\\x";
      out.push_back(kHex[c >> 4]);
      out.push_back(kHex[c & 0xf]);
    }
  }
  return out;
}

bool is_printable(std::string_view text) {
  return std::all_of(text.begin(), text.end(), [](char ch) {
    const auto c = static_cast<unsigned char>(ch);
    return c >= 0x20 && c < 0x7f;
  });
}

std::string name_text(std::string_view name) {
  return !name.empty() && is_printable(name) ? std::string(name) : quote_token(name);
}

std::string quote_token(std::string_view token) {
  constexpr std::size_t kShown = 40;
  return "'" + escaped(token.substr(0, kShown)) + (token.size() > kShown ? "...'" : "'");
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

std::string to_lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; });
  return out;
}

}  // namespace softgrasp::core
