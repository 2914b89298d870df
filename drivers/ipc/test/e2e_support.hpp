#pragma once
// Shared by the multi-process tests: launching the peer program and
// polling an in-process reader while checking every value it delivers.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "child_process.hpp"
#include "softgrasp/ipc/clock.hpp"
#include "softgrasp/ipc/latest_value_channel.hpp"
#include "stress_payload.hpp"

namespace softgrasp::ipc::testing {

inline std::vector<std::string> peer(const std::vector<std::string>& args) {
  // Built front to back: GCC 12 at -O2 reports a false -Warray-bounds for
  // vector<string>::insert at begin() (inside libstdc++).
  std::vector<std::string> command;
  command.reserve(args.size() + 1);
  command.emplace_back(IPC_TEST_PEER);
  command.insert(command.end(), args.begin(), args.end());
  return command;
}

/// Integrity counters over everything a reader delivered.
struct Verified {
  std::uint64_t updated = 0;
  std::uint64_t corrupt = 0;     // payload words inconsistent: a torn payload was accepted
  std::uint64_t mismatched = 0;  // payload counter != slot write count
  std::uint64_t backwards = 0;   // sequence went down within a generation
  std::uint64_t last_generation = 0;
  std::uint64_t last_sequence = 0;

  void check(const ReadInfo& r, const StressPayload& v) {
    if (!r.updated) return;
    ++updated;
    corrupt += v.intact() ? 0 : 1;
    mismatched += v.counter == r.sequence ? 0 : 1;
    if (r.generation == last_generation && r.sequence < last_sequence) ++backwards;
    last_generation = r.generation;
    last_sequence = r.sequence;
  }
};

/// Reads until `done(info)` or the timeout; returns the last ReadInfo.
inline ReadInfo poll_until(LatestValueReader<StressPayload>& reader, Verified& verified,
                           std::chrono::milliseconds timeout,
                           const std::function<bool(const ReadInfo&)>& done) {
  const std::int64_t end = monotonic_now_ns() + static_cast<std::int64_t>(timeout.count()) * 1'000'000;
  ReadInfo r;
  do {
    r = reader.read();
    verified.check(r, reader.value());
    if (done(r)) return r;
  } while (monotonic_now_ns() < end);
  return r;
}

}  // namespace softgrasp::ipc::testing
