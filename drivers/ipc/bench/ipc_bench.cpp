// Shared-memory channel figures (docs/bench/ipc.md):
//  - read / write cost of a latest-value slot per payload size (64 B, 1 KiB,
//    16 KiB, 200 KiB), against a plain memcpy of the same size;
//  - the "nothing new" poll (read_if_new) a fast loop does on a slow channel;
//  - ring push + pop of a GripperCommand;
//  - write -> read latency between two processes (fork; and two threads):
//    ping-pong through two slots, one-way = round trip / 2, with p50 / p99 /
//    p99.9 / max from manual timing.
//
//   ipc_bench [--benchmark_filter=...]

#include <benchmark/benchmark.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "softgrasp/ipc/clock.hpp"
#include "softgrasp/ipc/latest_value_channel.hpp"
#include "softgrasp/ipc/payloads.hpp"
#include "softgrasp/ipc/ring_channel.hpp"
#include "softgrasp/ipc/segment_name.hpp"

namespace {

using namespace softgrasp::ipc;

template <std::size_t Bytes>
struct BenchPayload {
  static constexpr std::uint32_t kTypeId = 0x5347E000 + static_cast<std::uint32_t>(Bytes / 64);
  static constexpr std::uint32_t kLayoutVersion = 1;
  std::array<std::uint64_t, Bytes / 8> words{};
};

std::string bench_name(const char* tag) {
  static int counter = 0;
  return segment_name("bench" + std::to_string(getpid()), tag + std::to_string(counter++));
}

// Removes the segment names on scope exit.
struct Names {
  std::vector<std::string> names;
  const std::string& add(const char* tag) { return names.emplace_back(bench_name(tag)); }
  ~Names() {
    for (const auto& n : names) unlink_segment(n);
  }
};

// --- single-thread costs -----------------------------------------------------

template <std::size_t Bytes>
void BM_SlotRead(benchmark::State& state) {
  Names names;
  const std::string& name = names.add("read");
  LatestValueWriter<BenchPayload<Bytes>> writer{WriterOptions(name)};
  LatestValueReader<BenchPayload<Bytes>> reader{ReaderOptions(name)};
  auto value = std::make_unique<BenchPayload<Bytes>>();
  writer.write(*value);
  for (auto _ : state) {
    ReadInfo r = reader.read();
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(reader.value().words[0]);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * Bytes));
}

template <std::size_t Bytes>
void BM_SlotWrite(benchmark::State& state) {
  Names names;
  LatestValueWriter<BenchPayload<Bytes>> writer{WriterOptions(names.add("write"))};
  auto value = std::make_unique<BenchPayload<Bytes>>();
  for (auto _ : state) {
    ++value->words[0];
    writer.write(*value);
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * Bytes));
}

template <std::size_t Bytes>
void BM_MemcpyBaseline(benchmark::State& state) {
  auto a = std::make_unique<BenchPayload<Bytes>>();
  auto b = std::make_unique<BenchPayload<Bytes>>();
  for (auto _ : state) {
    std::memcpy(b.get(), a.get(), Bytes);
    benchmark::DoNotOptimize(b->words[0]);
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * Bytes));
}

template <std::size_t Bytes>
void BM_ReadIfNewUnchanged(benchmark::State& state) {
  Names names;
  const std::string& name = names.add("poll");
  LatestValueWriter<BenchPayload<Bytes>> writer{WriterOptions(name)};
  LatestValueReader<BenchPayload<Bytes>> reader{ReaderOptions(name)};
  auto value = std::make_unique<BenchPayload<Bytes>>();
  writer.write(*value);
  (void)reader.read();
  for (auto _ : state) {
    ReadInfo r = reader.read_if_new();
    benchmark::DoNotOptimize(r);
  }
}

void BM_RingPushPop(benchmark::State& state) {
  Names names;
  const std::string& name = names.add("ring");
  WriterOptions wo(name);
  wo.ring_capacity = 64;
  RingWriter<GripperCommand> writer(wo);
  RingReader<GripperCommand> reader{ReaderOptions(name)};
  GripperCommand c{};
  GripperCommand out{};
  for (auto _ : state) {
    ++c.sequence;
    benchmark::DoNotOptimize(writer.push(c));
    ReadInfo r = reader.pop(out);
    benchmark::DoNotOptimize(r);
  }
}

// --- ping-pong latency -------------------------------------------------------

constexpr std::uint64_t kStop = ~std::uint64_t{0};

void pin_to_cpu(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu % static_cast<int>(std::max(1u, std::thread::hardware_concurrency())), &set);
  sched_setaffinity(0, sizeof set, &set);
}

// The echo side: returns every ping on the pong channel until kStop, or
// after 10 s without a ping (never spins forever).
template <std::size_t Bytes>
void echo(const std::string& ping, const std::string& pong) {
  ReaderOptions ro(ping);
  ro.reattach_interval_ns = 0;
  LatestValueReader<BenchPayload<Bytes>> in(ro);
  LatestValueWriter<BenchPayload<Bytes>> out{WriterOptions(pong)};
  std::int64_t last_ping = monotonic_now_ns();
  for (std::uint64_t spins = 0;; ++spins) {
    if (in.read_if_new().updated) {
      if (in.value().words[0] == kStop) return;
      out.write(in.value());
      last_ping = monotonic_now_ns();
    } else if ((spins & 0xFFFF) == 0 && monotonic_now_ns() - last_ping > 10'000'000'000) {
      return;
    }
  }
}

// One round trip per iteration; reports mean RTT as the time and one-way
// percentiles as counters.
template <std::size_t Bytes>
void ping_pong(benchmark::State& state, bool processes) {
  Names names;
  const std::string ping = names.add("ping");
  const std::string pong = names.add("pong");
  LatestValueWriter<BenchPayload<Bytes>> out{WriterOptions(ping)};
  pid_t child = -1;
  std::thread thread;
  if (processes) {
    child = fork();
    if (child == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      pin_to_cpu(1);
      echo<Bytes>(ping, pong);
      _exit(0);
    }
  } else {
    thread = std::thread([&] {
      pin_to_cpu(1);
      echo<Bytes>(ping, pong);
    });
  }
  cpu_set_t saved;
  sched_getaffinity(0, sizeof saved, &saved);
  pin_to_cpu(0);

  ReaderOptions ro(pong);
  ro.reattach_interval_ns = 0;
  LatestValueReader<BenchPayload<Bytes>> in(ro);
  auto value = std::make_unique<BenchPayload<Bytes>>();
  // Wait for the echo side's segment, then warm up.
  std::uint64_t n = 0;
  const auto round_trip = [&] {
    value->words[0] = ++n;
    const std::int64_t t0 = monotonic_now_ns();
    out.write(*value);
    while (!(in.read_if_new().updated && in.value().words[0] == n)) {
    }
    return monotonic_now_ns() - t0;
  };
  while (in.read().status == Status::kAbsent) std::this_thread::yield();
  for (int i = 0; i < 1000; ++i) round_trip();

  std::vector<std::int64_t> rtt;
  rtt.reserve(static_cast<std::size_t>(state.max_iterations));
  for (auto _ : state) {
    const std::int64_t ns = round_trip();
    rtt.push_back(ns);
    state.SetIterationTime(static_cast<double>(ns) * 1e-9);
  }

  value->words[0] = kStop;
  out.write(*value);
  if (processes) {
    int status = 0;
    waitpid(child, &status, 0);
  } else {
    thread.join();
  }
  sched_setaffinity(0, sizeof saved, &saved);

  std::sort(rtt.begin(), rtt.end());
  const auto pct = [&](double p) {
    const auto i = static_cast<std::size_t>(p * static_cast<double>(rtt.size() - 1));
    return static_cast<double>(rtt[i]) / 2.0;  // one-way
  };
  state.counters["oneway_p50_ns"] = pct(0.50);
  state.counters["oneway_p99_ns"] = pct(0.99);
  state.counters["oneway_p999_ns"] = pct(0.999);
  state.counters["oneway_max_ns"] = static_cast<double>(rtt.back()) / 2.0;
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * Bytes * 2));
}

template <std::size_t Bytes>
void BM_PingPongProcesses(benchmark::State& state) {
  ping_pong<Bytes>(state, true);
}
template <std::size_t Bytes>
void BM_PingPongThreads(benchmark::State& state) {
  ping_pong<Bytes>(state, false);
}

constexpr std::size_t k64B = 64;
constexpr std::size_t k1KiB = 1024;
constexpr std::size_t k16KiB = 16 * 1024;
constexpr std::size_t k200KiB = 200 * 1024;

BENCHMARK(BM_SlotRead<k64B>);
BENCHMARK(BM_SlotRead<k1KiB>);
BENCHMARK(BM_SlotRead<k16KiB>);
BENCHMARK(BM_SlotRead<k200KiB>);
BENCHMARK(BM_SlotWrite<k64B>);
BENCHMARK(BM_SlotWrite<k1KiB>);
BENCHMARK(BM_SlotWrite<k16KiB>);
BENCHMARK(BM_SlotWrite<k200KiB>);
BENCHMARK(BM_MemcpyBaseline<k64B>);
BENCHMARK(BM_MemcpyBaseline<k1KiB>);
BENCHMARK(BM_MemcpyBaseline<k16KiB>);
BENCHMARK(BM_MemcpyBaseline<k200KiB>);
BENCHMARK(BM_ReadIfNewUnchanged<k64B>);
BENCHMARK(BM_ReadIfNewUnchanged<k200KiB>);
BENCHMARK(BM_RingPushPop);
BENCHMARK(BM_PingPongProcesses<k64B>)->UseManualTime()->Iterations(50000);
BENCHMARK(BM_PingPongProcesses<k1KiB>)->UseManualTime()->Iterations(50000);
BENCHMARK(BM_PingPongProcesses<k16KiB>)->UseManualTime()->Iterations(10000);
BENCHMARK(BM_PingPongProcesses<k200KiB>)->UseManualTime()->Iterations(2000);
BENCHMARK(BM_PingPongThreads<k64B>)->UseManualTime()->Iterations(50000);

}  // namespace
