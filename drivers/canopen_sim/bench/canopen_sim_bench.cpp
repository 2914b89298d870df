// The cost of the mock arm's bus: one 1 ms cycle of six joints and the
// gripper in cyclic synchronous position (SYNC, each drive's two TPDOs,
// seven RPDOs, the motion of 1 ms in 0.2 ms steps), on the virtual bus with
// a manual clock. The mock must run far faster than the 1 kHz it stands in for.

#include <benchmark/benchmark.h>

#include <array>
#include <cstdlib>
#include <memory>

#include "softgrasp/can/virtual_bus.hpp"
#include "softgrasp/canopen_sim/simulated_drive.hpp"
#include "softgrasp/canopen_sim/simulated_gripper.hpp"

namespace {

using namespace softgrasp;

std::int64_t g_now_ns = 0;
std::int64_t manual_clock() noexcept { return g_now_ns; }

void sdo_write(can::CanChannel& ch, canopen::NodeId node, std::uint16_t index, std::uint8_t sub,
               std::uint32_t value, int size) {
  can::CanFrame f = can::make_frame(canopen::cob::sdo_request(node), {});
  f.dlc = 8;
  f.data = {static_cast<std::uint8_t>(0x23 | ((4 - size) << 2)),
            static_cast<std::uint8_t>(index),
            static_cast<std::uint8_t>(index >> 8),
            sub,
            static_cast<std::uint8_t>(value),
            static_cast<std::uint8_t>(value >> 8),
            static_cast<std::uint8_t>(value >> 16),
            static_cast<std::uint8_t>(value >> 24)};
  ch.send(f);
}

void BM_SevenDriveCycle(benchmark::State& state) {
  g_now_ns = 0;
  can::VirtualBusOptions options;
  options.clock = &manual_clock;
  can::VirtualBus bus(options);
  auto master = bus.open_channel("master");
  std::array<std::unique_ptr<canopen_sim::SimulatedDrive>, 7> drives;
  for (int j = 0; j < 6; ++j) {
    canopen_sim::DriveConfig c;
    c.node_id = static_cast<canopen::NodeId>(j + 1);
    drives[j] = std::make_unique<canopen_sim::SimulatedDrive>(c);
  }
  canopen_sim::GripperConfig gripper;
  gripper.drive.initial_position = 0.0;  // closed, where the set-points start
  drives[6] = std::make_unique<canopen_sim::SimulatedGripper>(gripper);
  for (auto& d : drives) bus.attach(*d);
  g_now_ns += 1'000'000;
  bus.advance();
  for (auto& d : drives) {
    const canopen::NodeId n = d->node_id();
    // CiA 301's remapping procedure: invalid, sub 0 = 0, entries, sub 0, synchronous, valid.
    const auto map = [&](std::uint16_t comm, std::uint32_t cob, std::uint32_t first, std::uint32_t second) {
      const auto mapping = static_cast<std::uint16_t>(comm + 0x200);
      sdo_write(*master, n, comm, 1, cob | 0x80000000U, 4);
      sdo_write(*master, n, mapping, 0, 0, 1);
      sdo_write(*master, n, mapping, 1, first, 4);
      sdo_write(*master, n, mapping, 2, second, 4);
      sdo_write(*master, n, mapping, 0, 2, 1);
      sdo_write(*master, n, comm, 2, 1, 1);
      sdo_write(*master, n, comm, 1, cob, 4);
    };
    map(0x1400, 0x200U + n, 0x60400010, 0x607A0020);  // RPDO1: controlword + target
    map(0x1800, 0x180U + n, 0x60410010, 0x60640020);  // TPDO1: statusword + position
    sdo_write(*master, n, 0x1801, 2, 1, 1);
    sdo_write(*master, n, 0x6060, 0, 8, 1);
    for (const std::uint16_t cw : {0x06, 0x07, 0x0F}) sdo_write(*master, n, 0x6040, 0, cw, 2);
  }
  master->send(can::make_frame(canopen::cob::kNmt, {0x01, 0x00}));
  can::CanFrame frame;
  std::int64_t k = 0;
  std::uint32_t t = 0;
  for (auto _ : state) {
    master->send(can::make_frame(canopen::cob::kSync, {}));
    // A triangle between 0 and 40000 counts at 5 counts per cycle: inside every drive's range.
    const std::int64_t phase = k++ % 16000;
    t = static_cast<std::uint32_t>(5 * (phase < 8000 ? phase : 16000 - phase));
    for (auto& d : drives) {
      master->send(can::make_frame(
          0x200U + d->node_id(), {0x0F, 0x00, static_cast<std::uint8_t>(t), static_cast<std::uint8_t>(t >> 8),
                                  static_cast<std::uint8_t>(t >> 16), static_cast<std::uint8_t>(t >> 24)}));
    }
    g_now_ns += 1'000'000;
    bus.advance();
    while (master->receive(frame) == can::IoStatus::kOk) benchmark::DoNotOptimize(frame);
  }
  for (auto& d : drives) {
    if (d->snapshot().drive != canopen::DriveState::kOperationEnabled ||
        std::abs(d->snapshot().position - static_cast<std::int32_t>(t)) > 100) {
      state.SkipWithError("a drive did not follow its set-points");
    }
    bus.detach(*d);
  }
  state.counters["cycles_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SevenDriveCycle);

}  // namespace
