#include "softgrasp/dds/wakeup.hpp"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <climits>
#include <ctime>

namespace softgrasp::dds {

namespace {
// std::atomic<uint32_t> is a plain 32-bit word: the futex operates on it.
long futex(std::atomic<std::uint32_t>* word, int op, std::uint32_t value, const timespec* timeout) noexcept {
  return syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(word), op, value, timeout, nullptr, 0);
}
static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t));
}  // namespace

void Wakeup::notify() noexcept {
  sequence_.fetch_add(1, std::memory_order_seq_cst);
  if (sleepers_.load(std::memory_order_seq_cst) != 0)
    (void)futex(&sequence_, FUTEX_WAKE_PRIVATE, INT_MAX, nullptr);
}

void Wakeup::wait_for(std::uint32_t seen, std::chrono::nanoseconds timeout) noexcept {
  if (timeout <= std::chrono::nanoseconds::zero()) return;
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(timeout.count() / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(timeout.count() % 1'000'000'000);
  sleepers_.fetch_add(1, std::memory_order_seq_cst);
  // FUTEX_WAIT returns at once if the word no longer equals `seen`: a
  // notify() between sequence() and here is never lost.
  if (sequence_.load(std::memory_order_seq_cst) == seen)
    (void)futex(&sequence_, FUTEX_WAIT_PRIVATE, seen, &ts);
  sleepers_.fetch_sub(1, std::memory_order_seq_cst);
}

}  // namespace softgrasp::dds
