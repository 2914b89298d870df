// The other process of the multi-process ipc tests: a producer or a
// consumer of one channel, driven by command-line flags, reporting on stdout
// as "ready ..." / "stalled ..." / "done key=value ..." lines.
//
//   ipc_test_peer write-latest --name N [--payload v1|v2|other] [--duration-ms D]
//                              [--max-updates M] [--period-us P] [--stall-after K]
//   ipc_test_peer read-latest  --name N [--duration-ms D] [--stale-ms S]
//   ipc_test_peer write-ring   --name N --count M [--capacity C] [--on-full drop|retry]
//                              [--duration-ms D]
//   ipc_test_peer read-ring    --name N --count M [--duration-ms D]   (a ring consumer, e.g. an arm driver)
//
// Every mode is bounded in time, and the process dies with its parent
// (PR_SET_PDEATHSIG), so a crashed test never leaves a spinning peer.

#include <sys/prctl.h>
#include <unistd.h>

#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <memory>
#include <string>
#include <string_view>

#include "softgrasp/core/text.hpp"
#include "softgrasp/ipc/clock.hpp"
#include "softgrasp/ipc/latest_value_channel.hpp"
#include "softgrasp/ipc/ring_channel.hpp"
#include "stress_payload.hpp"

namespace {

using namespace softgrasp::ipc;
using softgrasp::ipc::testing::OtherPayload;
using softgrasp::ipc::testing::StressMessage;
using softgrasp::ipc::testing::StressPayload;
using softgrasp::ipc::testing::StressPayloadV2;

struct Flags {
  std::string mode;
  std::string name;
  std::string payload = "v1";
  std::string on_full = "drop";
  std::int64_t duration_ms = 3000;
  std::int64_t max_updates = 3'000'000;
  std::int64_t period_us = 0;
  std::int64_t stall_after = 0;
  std::int64_t stale_ms = 50;
  std::int64_t count = 0;
  std::int64_t capacity = 64;
};

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr, "ipc_test_peer: %s\n", why);
  std::exit(2);
}

/// A whole decimal integer, or usage() naming the flag.
std::int64_t integer(std::string_view flag, const char* value) {
  const auto parsed = softgrasp::core::parse_integer(value);
  if (!parsed) {
    std::fprintf(stderr, "ipc_test_peer: %.*s: expected an integer, got '%s'\n",
                 static_cast<int>(flag.size()), flag.data(), softgrasp::core::escaped(value).c_str());
    std::exit(2);
  }
  return *parsed;
}

Flags parse(int argc, char** argv) {
  if (argc < 2) usage("missing mode");
  Flags f;
  f.mode = argv[1];
  for (int i = 2; i < argc; i += 2) {
    if (i + 1 >= argc) usage("flag without value");
    const std::string_view k = argv[i];
    const char* v = argv[i + 1];
    if (k == "--name")
      f.name = v;
    else if (k == "--payload")
      f.payload = v;
    else if (k == "--on-full")
      f.on_full = v;
    else if (k == "--duration-ms")
      f.duration_ms = integer(k, v);
    else if (k == "--max-updates")
      f.max_updates = integer(k, v);
    else if (k == "--period-us")
      f.period_us = integer(k, v);
    else if (k == "--stall-after")
      f.stall_after = integer(k, v);
    else if (k == "--stale-ms")
      f.stale_ms = integer(k, v);
    else if (k == "--count")
      f.count = integer(k, v);
    else if (k == "--capacity")
      f.capacity = integer(k, v);
    else
      usage("unknown flag");
  }
  if (f.name.empty()) usage("--name is required");
  return f;
}

void sleep_us(std::int64_t us) {
  timespec ts{static_cast<time_t>(us / 1'000'000), static_cast<long>((us % 1'000'000) * 1000)};
  nanosleep(&ts, nullptr);
}

template <class Payload>
int write_latest(const Flags& f) {
  LatestValueWriter<Payload> writer{WriterOptions(f.name)};
  std::printf("ready gen=%llu pid=%d\n", static_cast<unsigned long long>(writer.generation()), getpid());
  std::fflush(stdout);
  auto payload = std::make_unique<Payload>();
  const std::int64_t end = monotonic_now_ns() + f.duration_ms * 1'000'000;
  std::int64_t n = 0;
  while (n < f.max_updates && monotonic_now_ns() < end) {
    ++n;
    payload->fill(static_cast<std::uint64_t>(n));
    if (f.stall_after > 0 && n > f.stall_after) {
      // Stop between the two sequence increments, half-way through the
      // payload, and wait to be SIGKILLed (bounded: 10 s).
      writer.abandon_write_for_testing(*payload, sizeof(Payload) / 2);
      std::printf("stalled seq=%lld\n", static_cast<long long>(n - 1));
      std::fflush(stdout);
      sleep_us(10'000'000);
      _exit(3);
    }
    writer.write(*payload);
    if (f.period_us > 0) sleep_us(f.period_us);
  }
  std::printf("done updates=%lld\n", static_cast<long long>(n));
  std::fflush(stdout);
  return 0;
}

int read_latest(const Flags& f) {
  ReaderOptions options(f.name);
  options.stale_after_ns = f.stale_ms * 1'000'000;
  LatestValueReader<StressPayload> reader(options);
  const std::int64_t end = monotonic_now_ns() + f.duration_ms * 1'000'000;
  std::uint64_t reads = 0, corrupt = 0, mismatched = 0, backwards = 0, last_seq = 0, last_gen = 0;
  while (monotonic_now_ns() < end) {
    const ReadInfo r = reader.read();
    ++reads;
    if (!r.updated) continue;
    const StressPayload& v = reader.value();
    if (!v.intact()) ++corrupt;                 // a torn payload was accepted
    if (v.counter != r.sequence) ++mismatched;  // payload and slot metadata disagree
    if (r.generation == last_gen && r.sequence < last_seq) ++backwards;
    last_gen = r.generation;
    last_seq = r.sequence;
  }
  const ReaderStats& s = reader.stats();
  std::printf(
      "done reads=%llu updated=%llu fresh=%llu stale=%llu empty=%llu busy=%llu torn=%llu absent=%llu "
      "incompatible=%llu retries=%llu corrupt=%llu mismatched=%llu backwards=%llu last_seq=%llu\n",
      static_cast<unsigned long long>(reads), static_cast<unsigned long long>(s.updated),
      static_cast<unsigned long long>(s.fresh), static_cast<unsigned long long>(s.stale),
      static_cast<unsigned long long>(s.empty), static_cast<unsigned long long>(s.busy),
      static_cast<unsigned long long>(s.torn), static_cast<unsigned long long>(s.absent),
      static_cast<unsigned long long>(s.incompatible), static_cast<unsigned long long>(s.retries),
      static_cast<unsigned long long>(corrupt), static_cast<unsigned long long>(mismatched),
      static_cast<unsigned long long>(backwards), static_cast<unsigned long long>(last_seq));
  std::fflush(stdout);
  return 0;
}

int write_ring(const Flags& f) {
  WriterOptions options(f.name);
  options.ring_capacity = static_cast<std::uint32_t>(f.capacity);
  RingWriter<StressMessage> writer(options);
  std::printf("ready gen=%llu pid=%d\n", static_cast<unsigned long long>(writer.generation()), getpid());
  std::fflush(stdout);
  const std::int64_t end = monotonic_now_ns() + f.duration_ms * 1'000'000;
  const bool retry = f.on_full == "retry";
  StressMessage m;
  std::int64_t sent = 0, refused = 0;
  for (std::int64_t n = 1; n <= f.count && monotonic_now_ns() < end; ++n) {
    m.fill(static_cast<std::uint64_t>(n));
    while (!writer.push(m)) {
      ++refused;
      if (!retry || monotonic_now_ns() >= end) break;
      sched_yield();  // full: let the consumer run (two shared cores)
    }
    ++sent;
  }
  std::printf("done sent=%lld refused=%lld dropped=%llu\n", static_cast<long long>(sent),
              static_cast<long long>(refused), static_cast<unsigned long long>(writer.dropped()));
  std::fflush(stdout);
  return 0;
}

/// A ring consumer as an arm driver is one: attaches (its first attach
/// drops what a predecessor left queued), says "ready", then pops until M
/// messages arrived or the time is up, and reports the first and last.
int read_ring(const Flags& f) {
  ReaderOptions options(f.name);
  options.stale_after_ns = 10'000'000'000;
  RingReader<StressMessage> reader(options);
  StressMessage m;
  // Attach now, so "ready" means the backlog is gone.
  (void)reader.backlog();
  std::printf("ready discarded=%llu\n", static_cast<unsigned long long>(reader.stats().discarded_on_attach));
  std::fflush(stdout);
  const std::int64_t end = monotonic_now_ns() + f.duration_ms * 1'000'000;
  std::int64_t received = 0;
  std::uint64_t first = 0, last = 0;
  while (received < f.count && monotonic_now_ns() < end) {
    const ReadInfo r = reader.pop(m);
    if (!r.updated) {
      sched_yield();
      continue;
    }
    if (received++ == 0) first = m.counter;
    last = m.counter;
  }
  std::printf("done received=%lld first=%llu last=%llu discarded=%llu\n", static_cast<long long>(received),
              static_cast<unsigned long long>(first), static_cast<unsigned long long>(last),
              static_cast<unsigned long long>(reader.stats().discarded_on_attach));
  std::fflush(stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (getppid() == 1) return 4;  // parent already gone
  try {
    const Flags f = parse(argc, argv);
    if (f.mode == "write-latest") {
      if (f.payload == "v1") return write_latest<StressPayload>(f);
      if (f.payload == "v2") return write_latest<StressPayloadV2>(f);
      if (f.payload == "other") return write_latest<OtherPayload>(f);
      usage("unknown --payload");
    }
    if (f.mode == "read-latest") return read_latest(f);
    if (f.mode == "write-ring") return write_ring(f);
    if (f.mode == "read-ring") return read_ring(f);
    usage("unknown mode");
  } catch (const std::exception& e) {
    std::printf("error %s\n", e.what());
    std::fflush(stdout);
    return 1;
  }
}
