#pragma once
// Settings of a channel endpoint, filled from the cell config at setup.
//
//   WriterOptions o(segment_name("cell1", "arm_state"));
//   o.group = "softgrasp";
//
// (Constructed from the name, then fields assigned: g++ 12 warns about
// designated initialisers that omit fields, and warnings are errors here.)

#include <sys/types.h>

#include <cstdint>
#include <string>
#include <utility>

#include "softgrasp/ipc/clock.hpp"

namespace softgrasp::ipc {

struct WriterOptions {
  explicit WriterOptions(std::string segment) : name(std::move(segment)) {}

  /// Full segment name, normally segment_name(cell, channel).
  std::string name;
  /// Group to hand the segment to (name or numeric gid); empty keeps the
  /// producer's effective group. Readers in that group can open it.
  std::string group;
  /// Permission bits, applied with fchmod so the umask cannot narrow them.
  mode_t mode = 0660;
  /// Ring channels only: entries, a power of two in [1, 65536].
  std::uint32_t ring_capacity = 64;
  /// Stamps write times and heartbeats.
  ClockFn clock = &monotonic_now_ns;
  /// Remove the name on destruction (tests). Off in production: a segment
  /// left behind shows readers a closed producer rather than nothing.
  bool unlink_on_close = false;
};

struct ReaderOptions {
  explicit ReaderOptions(std::string segment) : name(std::move(segment)) {}

  /// Full segment name, normally segment_name(cell, channel).
  std::string name;
  /// The producer counts as alive while its heartbeat is at most this old
  /// [ns]. Per channel: a few producer periods (camera 30 Hz -> ~100 ms,
  /// arm 1 kHz -> ~10 ms).
  std::int64_t stale_after_ns = 100'000'000;
  /// While not fresh (absent, stale, torn, incompatible) the reader
  /// re-checks the name for a replacement segment at most this often [ns];
  /// each check is shm_open + fstat (+ mmap when it changed).
  std::int64_t reattach_interval_ns = 20'000'000;
  /// Latest-value: seqlock attempts per read before reporting kBusy (>= 1).
  std::uint32_t max_attempts = 16;
  /// Ages heartbeats; must be the producer's clock (CLOCK_MONOTONIC).
  ClockFn clock = &monotonic_now_ns;
  /// Ring consumers: on this reader's first attach, drop what was written
  /// before it was created (for a predecessor that died), so a
  /// restarted arm driver is never handed the moves of the past
  /// (docs/ipc.md, "Crash and restart"). Off: at-least-once across a
  /// consumer restart (tests of the ring's FIFO order).
  bool discard_backlog_on_attach = true;
};

}  // namespace softgrasp::ipc
