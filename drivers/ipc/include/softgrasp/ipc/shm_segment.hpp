#pragma once
// RAII owner of one POSIX shared-memory object: its file descriptor and (at
// most) one mapping of it. Non-copyable (two owners would double-unmap),
// movable (the mapping address does not change on move, so views into it
// stay valid).
//
// Every operation is noexcept and allocation-free and reports failure as an
// OsError value: the reader re-opens segments on its hot path when a
// producer restarts, and the setup code turns OsError into SystemError.

#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <expected>

namespace softgrasp::ipc {

/// A failed OS call: its name (static string) and errno.
struct OsError {
  const char* call = "";
  int error_number = 0;
};

/// Identity of a segment (the tmpfs inode behind the name). A producer that
/// restarts creates a new inode under the same name; readers compare
/// identities to notice the replacement. While a reader keeps the old
/// segment mapped its inode stays allocated, so the new one cannot reuse it.
struct FileId {
  dev_t device = 0;
  ino_t inode = 0;
  friend bool operator==(const FileId&, const FileId&) = default;
};

/// The file type (S_IFMT bits) of what sits under a shm name, by lstat of
/// /dev/shm/<name> (a symbolic link is S_IFLNK); 0 if nothing is there.
/// For messages about a name that is not a segment. noexcept, no allocation.
[[nodiscard]] mode_t file_type_at(const char* name) noexcept;

/// "a directory", "a symbolic link", "a FIFO", "a regular file", ... for a
/// file type from file_type_at() / st_mode.
[[nodiscard]] const char* file_type_name(mode_t type) noexcept;

class ShmSegment {
 public:
  enum class Access : std::uint8_t { kReadOnly, kReadWrite };

  ShmSegment() noexcept = default;
  ~ShmSegment();
  ShmSegment(const ShmSegment&) = delete;
  ShmSegment& operator=(const ShmSegment&) = delete;
  ShmSegment(ShmSegment&& other) noexcept;
  ShmSegment& operator=(ShmSegment&& other) noexcept;

  /// shm_open of an existing segment (no O_CREAT), then fstat for its size
  /// and identity. ENOENT means "no such channel (yet)".
  [[nodiscard]] static std::expected<ShmSegment, OsError> open(const char* name, Access access) noexcept;

  /// shm_open(O_CREAT | O_EXCL | O_RDWR): fails with EEXIST if the name is
  /// taken. The new object is empty (size 0) until resize().
  [[nodiscard]] static std::expected<ShmSegment, OsError> create_exclusive(const char* name,
                                                                           mode_t mode) noexcept;

  /// fchmod: shm_open's mode is filtered by the umask, so the producer sets
  /// the documented 0660 explicitly.
  [[nodiscard]] std::expected<void, OsError> set_mode(mode_t mode) noexcept;
  /// fchown(fd, -1, gid): hand the segment to the cell's group.
  [[nodiscard]] std::expected<void, OsError> set_group(gid_t gid) noexcept;
  /// ftruncate; new bytes read as zero (the initial state of every slot).
  [[nodiscard]] std::expected<void, OsError> resize(std::size_t bytes) noexcept;

  /// mmap(MAP_SHARED | MAP_POPULATE) of [0, bytes), replacing any previous
  /// mapping. PROT_READ for kReadOnly. MAP_POPULATE pre-faults the pages so
  /// the first read on the real-time path does not take page faults.
  /// `bytes` must not exceed file_size() (touching past EOF raises SIGBUS).
  [[nodiscard]] std::expected<void, OsError> map(std::size_t bytes) noexcept;

  /// Non-blocking exclusive open-file-description lock (F_OFD_SETLK) on one
  /// byte. Returns false if another open description holds it. The kernel
  /// drops the lock when the last descriptor closes, including on a crash,
  /// so a lock held means "a live process owns this role".
  [[nodiscard]] std::expected<bool, OsError> try_lock_byte(off_t byte) noexcept;

  /// Unmaps and closes (releasing any lock).
  void reset() noexcept;

  [[nodiscard]] bool is_open() const noexcept { return fd_ >= 0; }
  [[nodiscard]] bool is_mapped() const noexcept { return data_ != nullptr; }
  [[nodiscard]] int fd() const noexcept { return fd_; }
  [[nodiscard]] std::byte* data() const noexcept { return data_; }
  [[nodiscard]] std::size_t mapped_size() const noexcept { return mapped_size_; }
  /// Size from fstat at open/create, updated by resize().
  [[nodiscard]] std::size_t file_size() const noexcept { return file_size_; }
  [[nodiscard]] FileId id() const noexcept { return id_; }
  /// The S_IFMT bits from fstat: a segment is a regular file (S_IFREG); a
  /// directory or FIFO under the name is somebody else's file.
  [[nodiscard]] mode_t file_type() const noexcept { return file_type_; }
  [[nodiscard]] Access access() const noexcept { return access_; }

 private:
  ShmSegment(int fd, Access access) noexcept : fd_(fd), access_(access) {}
  [[nodiscard]] std::expected<void, OsError> stat_() noexcept;
  void unmap_() noexcept;

  int fd_ = -1;
  Access access_ = Access::kReadOnly;
  std::byte* data_ = nullptr;
  std::size_t mapped_size_ = 0;
  std::size_t file_size_ = 0;
  FileId id_{};
  mode_t file_type_ = 0;
};

}  // namespace softgrasp::ipc
