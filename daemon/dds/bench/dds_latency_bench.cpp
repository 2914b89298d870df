// tissue_state latency daemon -> subscriber on loopback, two processes.
//
//   dds_latency_bench pong CONFIG PREFIX [SECONDS]
//   dds_latency_bench ping CONFIG PREFIX [ROUNDTRIPS] [FEATURES] [bridge|bridge-fifo|direct]
//
// ping plays softgraspd: each sample goes the daemon's real path (the
// loop's push into BridgeChannels.tissue_state + wakeup.notify(), the
// bridge's publisher thread converts and dds_writes it). pong takes it and
// writes the same C sample back on PREFIX_echo/tissue_state; ping takes the
// echo, and one-way latency = round trip / 2 (what ddsperf ping/pong
// reports too). `direct` writes from the ping thread itself (no bridge
// hop): the difference to `bridge` is the cost of the publisher thread's
// wake-up, the rest is this DDS layer + Cyclone. `bridge-fifo` asks for
// SCHED_FIFO 10 on the publisher thread (as a daemon may configure it). Prints p50/p90/p99/max in
// microseconds. scripts/bench-dds.sh runs this beside ddsperf with the same config file.

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "softgrasp/dds/bridge.hpp"
#include "softgrasp/dds/endpoint.hpp"

namespace {

using namespace softgrasp;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int /*signal*/) { g_stop = 1; }

// XCDR1 size of a TissueState with n features and 2 arms [bytes] (for
// running ddsperf at the same payload size).
std::size_t serialized_size(std::size_t n) {
  std::size_t s = 8 + 8 + 4;         // time, step, mode
  s += 4 + 24 * n;                   // positions (length at offset 20, doubles 8-aligned at 24)
  s += 4;                            // targets' length
  s = (s + 7) / 8 * 8 + 24 * n;      // targets
  s += 24;                           // e_f, e_s, Chamfer
  s += 4 + 2 * 4;                    // grasp nodes
  s += 4;                            // last command's length
  s = (s + 7) / 8 * 8 + 2 * 24 + 8;  // last command, compliance age
  return s;
}

int run_pong(const std::string& config, const std::string& prefix, double seconds) {
  dds::Participant participant({config, 0});
  dds::Reader<dds::TissueStateTopic> reader(participant, prefix);
  dds::Writer<dds::TissueStateTopic> echo(participant, prefix + "_echo");
  std::printf("pong ready\n");
  std::fflush(stdout);
  const auto until = Clock::now() + std::chrono::duration<double>(seconds);
  std::uint64_t echoed = 0;
  while (g_stop == 0 && Clock::now() < until) {
    if (!reader.wait(100ms)) continue;
    while (reader.take_c([&](const softgrasp_msg_TissueState& s) {
      if (echo.write_c(s) == DDS_RETCODE_OK) ++echoed;
    }) != dds::TakeResult::kNone) {
    }
  }
  std::printf("pong echoed %llu\n", static_cast<unsigned long long>(echoed));
  return 0;
}

double percentile(std::vector<double>& v, double p) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

int run_ping(const std::string& config, const std::string& prefix, int roundtrips, std::uint32_t features,
             bool direct, int fifo_priority) {
  dds::Participant participant({config, 0});
  auto channels = std::make_unique<dds::BridgeChannels>();
  dds::BridgeSettings settings;
  settings.topic_prefix = prefix;
  settings.publisher_priority = fifo_priority;
  // Either path owns the one tissue_state writer of this process.
  std::unique_ptr<dds::DdsBridge> bridge;
  std::unique_ptr<dds::Writer<dds::TissueStateTopic>> writer;
  if (direct) {
    writer = std::make_unique<dds::Writer<dds::TissueStateTopic>>(participant, prefix);
  } else {
    bridge = std::make_unique<dds::DdsBridge>(participant, *channels, settings);
    bridge->start();
  }
  dds::Reader<dds::TissueStateTopic> echo(participant, prefix + "_echo");
  if (!echo.wait_for_writers(1, 30s)) {
    std::fprintf(stderr, "ping: no pong within 30 s\n");
    return 1;
  }
  std::this_thread::sleep_for(500ms);  // both directions matched

  auto state = std::make_unique<messages::TissueState>();
  auto back = std::make_unique<messages::TissueState>();
  state->mode = messages::Mode::kManipulating;
  state->feature_count = std::min(features, messages::kMaxFeatures);
  state->arm_count = 2;
  const int warmup = std::max(100, roundtrips / 20);
  std::vector<double> one_way_us;
  one_way_us.reserve(static_cast<std::size_t>(roundtrips));
  int lost = 0;
  for (int i = 0; i < warmup + roundtrips && g_stop == 0; ++i) {
    state->step = static_cast<std::uint64_t>(i + 1);
    const auto t0 = Clock::now();
    state->time_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(t0.time_since_epoch()).count();
    if (direct) {
      if (writer->write(*state) != DDS_RETCODE_OK) {
        ++lost;
        continue;
      }
    } else {
      if (!channels->tissue_state.try_push(*state)) {
        ++lost;
        continue;
      }
      channels->wakeup.notify();
    }
    bool got = false;
    const auto until = t0 + 1s;
    while (!got && Clock::now() < until) {
      if (echo.take_within(*back, until - Clock::now()) != dds::TakeResult::kSample) break;
      got = back->step == state->step;  // older echoes (after a loss) are skipped
    }
    const auto t1 = Clock::now();
    if (!got) {
      ++lost;
      continue;
    }
    if (i >= warmup) one_way_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / 2.0);
  }
  if (bridge) bridge->stop();
  if (one_way_us.empty()) {
    std::fprintf(stderr, "ping: no round trip completed\n");
    return 1;
  }
  std::vector<double> v = one_way_us;
  const double p50 = percentile(v, 0.50);
  const double p90 = percentile(v, 0.90);
  const double p99 = percentile(v, 0.99);
  const double mx = *std::max_element(one_way_us.begin(), one_way_us.end());
  fmt::print("softgrasp tissue_state ({} path, best effort): features {} size {} B roundtrips {} lost {}\n",
             direct ? "direct"
                    : (bridge && bridge->publisher_realtime() ? "bridge, publisher SCHED_FIFO 10" : "bridge"),
             state->feature_count, serialized_size(state->feature_count), one_way_us.size(), lost);
  fmt::print("one-way latency [us]: p50 {:.1f} p90 {:.1f} p99 {:.1f} max {:.1f}\n", p50, p90, p99, mx);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  if (argc < 4) {
    std::fprintf(
        stderr,
        "usage: dds_latency_bench pong CONFIG PREFIX [SECONDS]\n"
        "       dds_latency_bench ping CONFIG PREFIX [ROUNDTRIPS] [FEATURES] [bridge|bridge-fifo|direct]\n");
    return 2;
  }
  const std::string mode = argv[1];
  try {
    if (mode == "pong") return run_pong(argv[2], argv[3], argc > 4 ? std::atof(argv[4]) : 60.0);
    if (mode == "ping") {
      return run_ping(argv[2], argv[3], argc > 4 ? std::atoi(argv[4]) : 10000,
                      argc > 5 ? static_cast<std::uint32_t>(std::atoi(argv[5])) : 20U,
                      argc > 6 && std::string_view(argv[6]) == "direct",
                      argc > 6 && std::string_view(argv[6]) == "bridge-fifo" ? 10 : 0);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dds_latency_bench: %s\n", e.what());
    return 1;
  }
  return 2;
}
