// canopen_sim_responder: simulated CiA 402 drives and a gripper on a SocketCAN
// interface, the other end of the bus for a CANopen master (the vcan test
// guest's vcan0, or a real can0 for a bench test).
//
//   canopen_sim_responder [--interface vcan0] [--joints 1,2,3,4,5,6] [--gripper 7]
//                         [--duration S] [--heartbeat-ms N] [--max-velocity RAD/S]
//                         [--lag S] [--wait-us N] [--rcvbuf BYTES] [--ready FILE]
//
// The nodes are the same objects the in-process VirtualBus carries; a pump
// stands in for the bus: every frame the socket receives goes to each node's
// on_frame, the nodes' Transmitter writes to the socket, and on_time runs
// from CLOCK_MONOTONIC every time the loop wakes (a frame, or --wait-us
// without one) and, while frames keep coming, at least every --wait-us. The nodes do not see each other's
// frames (the socket does not loop its own frames back), which they never need: a drive answers the master
// only.
//
// Runs until SIGTERM / SIGINT or --duration; --ready FILE is created once the
// socket is bound, so a script can start the master after it. Exit status:
// 0 stopped normally, 2 bad arguments or no such interface, 3 the system
// refused (no AF_CAN), 1 the socket failed while running.

#include <atomic>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "softgrasp/can/socketcan_channel.hpp"
#include "softgrasp/can/virtual_bus.hpp"
#include "softgrasp/canopen/nmt.hpp"
#include "softgrasp/canopen_sim/simulated_drive.hpp"
#include "softgrasp/canopen_sim/simulated_gripper.hpp"
#include "softgrasp/core/error.hpp"

namespace {

using softgrasp::can::CanFrame;
using softgrasp::can::IoStatus;
using softgrasp::core::InputError;

std::atomic<bool> g_stop{false};

extern "C" void on_stop_signal(int /*signal*/) { g_stop.store(true, std::memory_order_relaxed); }

struct Options {
  std::string interface = "vcan0";
  std::vector<int> joints{1, 2, 3, 4, 5, 6};
  int gripper = 7;            // 0: none
  double duration_s = 0.0;    // 0: until a signal
  int heartbeat_ms = -1;      // <0: the drives' default
  double max_velocity = 0.0;  // <=0: the drives' default [rad/s]
  double lag_s = 0.0;         // <=0: the drives' default [s]
  std::int64_t wait_ns = 500'000;
  std::string ready_file;
  std::size_t receive_buffer_bytes = 1 << 20;  // capped by the kernel at net.core.rmem_max
};

double parse_number(std::string_view option, const std::string& text, double low, double high) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !(value >= low && value <= high)) {
    throw InputError("canopen_sim_responder: " + std::string(option) + ": expected a number in [" +
                     std::to_string(low) + ", " + std::to_string(high) + "], got '" + text + "'");
  }
  return value;
}

int parse_node_id(std::string_view option, const std::string& text) {
  const double id = parse_number(option, text, 1, 127);
  if (id != static_cast<int>(id)) {
    throw InputError("canopen_sim_responder: " + std::string(option) + ": node id expected, got '" + text +
                     "'");
  }
  return static_cast<int>(id);
}

Options parse_options(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (i + 1 >= argc)
      throw InputError("canopen_sim_responder: " + std::string(arg) + ": a value is missing");
    const std::string value = argv[++i];
    if (arg == "--interface") {
      o.interface = value;
    } else if (arg == "--joints") {
      o.joints.clear();
      std::size_t start = 0;
      while (start < value.size()) {
        const std::size_t comma = value.find(',', start);
        const std::size_t end = comma == std::string::npos ? value.size() : comma;
        o.joints.push_back(parse_node_id(arg, value.substr(start, end - start)));
        start = end + 1;
      }
    } else if (arg == "--gripper") {
      o.gripper = value == "0" ? 0 : parse_node_id(arg, value);
    } else if (arg == "--duration") {
      o.duration_s = parse_number(arg, value, 0, 1e6);
    } else if (arg == "--heartbeat-ms") {
      o.heartbeat_ms = static_cast<int>(parse_number(arg, value, 0, 65535));
    } else if (arg == "--max-velocity") {
      o.max_velocity = parse_number(arg, value, 1e-6, 1e3);
    } else if (arg == "--lag") {
      o.lag_s = parse_number(arg, value, 1e-6, 10);
    } else if (arg == "--wait-us") {
      o.wait_ns = static_cast<std::int64_t>(parse_number(arg, value, 10, 1e6) * 1000.0);
    } else if (arg == "--rcvbuf") {
      o.receive_buffer_bytes = static_cast<std::size_t>(parse_number(arg, value, 0, 1 << 30));
    } else if (arg == "--ready") {
      o.ready_file = value;
    } else {
      throw InputError("canopen_sim_responder: unknown option '" + std::string(arg) +
                       "' (--interface, --joints, --gripper, --duration, --heartbeat-ms, --max-velocity, "
                       "--lag, --wait-us, --rcvbuf, --ready)");
    }
  }
  for (const int id : o.joints) {
    if (id == o.gripper) {
      throw InputError("canopen_sim_responder: node " + std::to_string(id) +
                       " is both a joint and the gripper");
    }
  }
  return o;
}

/// The nodes' view of the socket: their frames go out at once, stamped with the pump's now.
class SocketTransmitter final : public softgrasp::can::Transmitter {
 public:
  explicit SocketTransmitter(softgrasp::can::CanChannel& channel) : channel_(channel) {}
  IoStatus send(const CanFrame& frame) noexcept override {
    const IoStatus s = channel_.send(frame);
    if (s != IoStatus::kOk) ++failures_;
    return s;
  }
  [[nodiscard]] std::int64_t now_ns() const noexcept override { return now_ns_; }
  /// Time never goes back for the nodes, whatever the clock reads.
  void set_now(std::int64_t now_ns) noexcept {
    if (now_ns > now_ns_) now_ns_ = now_ns;
  }
  [[nodiscard]] std::uint64_t failures() const noexcept { return failures_; }

 private:
  softgrasp::can::CanChannel& channel_;
  std::int64_t now_ns_ = 0;
  std::uint64_t failures_ = 0;
};

int run(const Options& o) {
  softgrasp::can::SocketCanOptions channel_options;
  channel_options.receive_buffer_bytes = o.receive_buffer_bytes;
  auto channel = softgrasp::can::SocketCanChannel::open(o.interface, channel_options);

  std::vector<std::unique_ptr<softgrasp::canopen_sim::SimulatedDrive>> nodes;
  auto tune = [&o](softgrasp::canopen_sim::DriveConfig& d, bool rotary) {
    if (o.heartbeat_ms >= 0) d.heartbeat_ms = static_cast<std::uint16_t>(o.heartbeat_ms);
    if (rotary && o.max_velocity > 0) d.max_velocity = o.max_velocity;
    if (o.lag_s > 0) d.lag_time_constant = o.lag_s;
  };
  for (const int id : o.joints) {
    softgrasp::canopen_sim::DriveConfig d;
    d.node_id = static_cast<softgrasp::canopen::NodeId>(id);
    tune(d, true);
    nodes.push_back(std::make_unique<softgrasp::canopen_sim::SimulatedDrive>(d));
  }
  if (o.gripper != 0) {
    softgrasp::canopen_sim::GripperConfig g;
    g.drive.node_id = static_cast<softgrasp::canopen::NodeId>(o.gripper);
    tune(g.drive, false);
    nodes.push_back(std::make_unique<softgrasp::canopen_sim::SimulatedGripper>(g));
  }

  std::signal(SIGTERM, on_stop_signal);
  std::signal(SIGINT, on_stop_signal);
  if (!o.ready_file.empty()) std::ofstream(o.ready_file) << "ready\n";
  std::printf("canopen_sim_responder: %zu nodes on %s\n", nodes.size(), o.interface.c_str());
  std::fflush(stdout);

  SocketTransmitter tx(*channel);
  const std::int64_t start = softgrasp::can::monotonic_now_ns();
  const std::int64_t end =
      o.duration_s > 0 ? start + static_cast<std::int64_t>(o.duration_s * 1e9) : INT64_MAX;
  std::uint64_t frames = 0;
  int status = 0;
  CanFrame frame;
  // on_time at least every wait_ns, also while frames keep coming: a pump
  // that only drained the socket would starve the heartbeats whenever it
  // falls behind the bus (as on the virtual bus, time passes before a frame).
  std::int64_t last_tick = INT64_MIN;
  auto tick = [&](bool always) {
    tx.set_now(softgrasp::can::monotonic_now_ns());
    if (!always && tx.now_ns() - last_tick < o.wait_ns) return;
    last_tick = tx.now_ns();
    for (auto& n : nodes) n->on_time(tx);
  };
  while (!g_stop.load(std::memory_order_relaxed)) {
    tick(true);
    if (tx.now_ns() >= end) break;
    const IoStatus waited = channel->wait_readable(tx.now_ns() + o.wait_ns);
    if (waited != IoStatus::kOk && waited != IoStatus::kEmpty) {
      std::fprintf(stderr, "canopen_sim_responder: wait_readable on %s: %s (errno %d)\n", o.interface.c_str(),
                   std::string(softgrasp::can::to_string(waited)).c_str(), channel->last_errno());
      status = 1;
      break;
    }
    for (;;) {
      const IoStatus r = channel->receive(frame);
      if (r == IoStatus::kEmpty) break;
      if (r != IoStatus::kOk) {
        std::fprintf(stderr, "canopen_sim_responder: receive on %s: %s (errno %d)\n", o.interface.c_str(),
                     std::string(softgrasp::can::to_string(r)).c_str(), channel->last_errno());
        status = 1;
        break;
      }
      ++frames;
      if (frame.kind == softgrasp::can::FrameKind::kError) continue;
      tick(false);
      for (auto& n : nodes) n->on_frame(frame, tx);
    }
    if (status != 0) break;
  }

  const auto c = channel->counters();
  timespec cpu{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu);
  std::printf("canopen_sim_responder: %.3f s CPU, ", static_cast<double>(cpu.tv_sec) + cpu.tv_nsec * 1e-9);
  std::printf(
      "%.3f s, %llu frames received, %llu sent, %llu send failures, %llu "
      "overruns\n",
      static_cast<double>(softgrasp::can::monotonic_now_ns() - start) * 1e-9,
      static_cast<unsigned long long>(frames), static_cast<unsigned long long>(c.frames_sent),
      static_cast<unsigned long long>(tx.failures()), static_cast<unsigned long long>(c.receive_overruns));
  for (const auto& n : nodes) {
    const auto s = n->snapshot();
    std::printf("  node %d: %s, %s, statusword 0x%04X, position %d counts\n", n->node_id(),
                std::string(softgrasp::canopen::to_string(s.nmt)).c_str(),
                std::string(softgrasp::canopen::to_string(s.drive)).c_str(), s.statusword, s.position);
  }
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parse_options(argc, argv));
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const softgrasp::core::SystemError& e) {
    std::fprintf(stderr, "canopen_sim_responder: %s\n", e.what());
    return 3;
  }
}
