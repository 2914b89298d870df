#include "softgrasp/ipc/shm_segment.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <utility>

namespace softgrasp::ipc {

namespace {
std::unexpected<OsError> fail(const char* call) noexcept { return std::unexpected(OsError{call, errno}); }
}  // namespace

mode_t file_type_at(const char* name) noexcept {
  char path[16 + NAME_MAX + 2];
  const int n = std::snprintf(path, sizeof(path), "/dev/shm/%s", name[0] == '/' ? name + 1 : name);
  struct stat st {};
  if (n < 0 || static_cast<std::size_t>(n) >= sizeof(path) || lstat(path, &st) != 0) return 0;
  return st.st_mode & S_IFMT;
}

const char* file_type_name(mode_t type) noexcept {
  switch (type & S_IFMT) {
    case S_IFREG:
      return "a regular file";
    case S_IFDIR:
      return "a directory";
    case S_IFLNK:
      return "a symbolic link";
    case S_IFIFO:
      return "a FIFO";
    case S_IFSOCK:
      return "a socket";
    case S_IFCHR:
      return "a character device";
    case S_IFBLK:
      return "a block device";
    case 0:
      return "nothing";
  }
  return "an unknown kind of file";
}

ShmSegment::~ShmSegment() { reset(); }

ShmSegment::ShmSegment(ShmSegment&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      access_(other.access_),
      data_(std::exchange(other.data_, nullptr)),
      mapped_size_(std::exchange(other.mapped_size_, 0)),
      file_size_(std::exchange(other.file_size_, 0)),
      id_(std::exchange(other.id_, FileId{})),
      file_type_(std::exchange(other.file_type_, 0)) {}

ShmSegment& ShmSegment::operator=(ShmSegment&& other) noexcept {
  if (this != &other) {
    reset();
    fd_ = std::exchange(other.fd_, -1);
    access_ = other.access_;
    data_ = std::exchange(other.data_, nullptr);
    mapped_size_ = std::exchange(other.mapped_size_, 0);
    file_size_ = std::exchange(other.file_size_, 0);
    id_ = std::exchange(other.id_, FileId{});
    file_type_ = std::exchange(other.file_type_, 0);
  }
  return *this;
}

std::expected<ShmSegment, OsError> ShmSegment::open(const char* name, Access access) noexcept {
  const int flags = access == Access::kReadOnly ? O_RDONLY : O_RDWR;
  const int fd = shm_open(name, flags, 0);
  if (fd < 0) return fail(access == Access::kReadOnly ? "shm_open(O_RDONLY)" : "shm_open(O_RDWR)");
  ShmSegment segment(fd, access);
  if (auto ok = segment.stat_(); !ok) return std::unexpected(ok.error());
  return segment;
}

std::expected<ShmSegment, OsError> ShmSegment::create_exclusive(const char* name, mode_t mode) noexcept {
  const int fd = shm_open(name, O_RDWR | O_CREAT | O_EXCL, mode);
  if (fd < 0) return fail("shm_open(O_CREAT|O_EXCL)");
  ShmSegment segment(fd, Access::kReadWrite);
  if (auto ok = segment.stat_(); !ok) return std::unexpected(ok.error());
  return segment;
}

std::expected<void, OsError> ShmSegment::stat_() noexcept {
  struct stat st {};
  if (fstat(fd_, &st) != 0) return fail("fstat");
  file_size_ = static_cast<std::size_t>(st.st_size);
  id_ = FileId{st.st_dev, st.st_ino};
  file_type_ = st.st_mode & S_IFMT;
  return {};
}

std::expected<void, OsError> ShmSegment::set_mode(mode_t mode) noexcept {
  if (fchmod(fd_, mode) != 0) return fail("fchmod");
  return {};
}

std::expected<void, OsError> ShmSegment::set_group(gid_t gid) noexcept {
  if (fchown(fd_, static_cast<uid_t>(-1), gid) != 0) return fail("fchown");
  return {};
}

std::expected<void, OsError> ShmSegment::resize(std::size_t bytes) noexcept {
  if (ftruncate(fd_, static_cast<off_t>(bytes)) != 0) return fail("ftruncate");
  file_size_ = bytes;
  return {};
}

std::expected<void, OsError> ShmSegment::map(std::size_t bytes) noexcept {
  unmap_();
  if (bytes == 0 || bytes > file_size_) {
    errno = EINVAL;
    return fail("mmap");
  }
  const int prot = access_ == Access::kReadOnly ? PROT_READ : PROT_READ | PROT_WRITE;
  void* p = mmap(nullptr, bytes, prot, MAP_SHARED | MAP_POPULATE, fd_, 0);
  if (p == MAP_FAILED) return fail("mmap");
  data_ = static_cast<std::byte*>(p);
  mapped_size_ = bytes;
  return {};
}

std::expected<bool, OsError> ShmSegment::try_lock_byte(off_t byte) noexcept {
  struct flock lock {};
  lock.l_type = F_WRLCK;
  lock.l_whence = SEEK_SET;
  lock.l_start = byte;
  lock.l_len = 1;
  lock.l_pid = 0;  // required 0 for OFD locks
  if (fcntl(fd_, F_OFD_SETLK, &lock) == 0) return true;
  if (errno == EAGAIN || errno == EACCES) return false;
  return fail("fcntl(F_OFD_SETLK)");
}

void ShmSegment::unmap_() noexcept {
  if (data_ != nullptr) {
    munmap(data_, mapped_size_);
    data_ = nullptr;
    mapped_size_ = 0;
  }
}

void ShmSegment::reset() noexcept {
  unmap_();
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  file_size_ = 0;
  id_ = FileId{};
  file_type_ = 0;
}

}  // namespace softgrasp::ipc
