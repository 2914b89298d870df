#include "shutdown_deadline.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <array>
#include <memory>
#include <thread>

namespace softgrasp::daemon {

void arm_shutdown_deadline(std::chrono::milliseconds timeout, int exit_code) {
  // Formatted now: at expiry the heap may be in any state (the main thread
  // may be inside free), so the thread only sleeps, writes and exits.
  auto message = std::make_shared<std::array<char, 160>>();
  const auto r = fmt::format_to_n(message->data(), message->size() - 1,
                                  "softgraspd: shutdown did not finish within {:g} s; exiting with code {}\n",
                                  1e-3 * static_cast<double>(timeout.count()), exit_code);
  const std::size_t length = r.size < message->size() - 1 ? r.size : message->size() - 1;
  std::thread([timeout, exit_code, message, length] {
    std::this_thread::sleep_for(timeout);
    (void)!::write(STDERR_FILENO, message->data(), length);
    ::_exit(exit_code);
  }).detach();
}

}  // namespace softgrasp::daemon
