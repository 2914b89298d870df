// CANopen master figures: the cost of one 1 kHz cycle of the arm (seven
// drives: process their TPDO1 + TPDO2 frames, then write_cycle building
// seven RPDOs and the SYNC), and of its parts (one Cia402Drive step, one
// TPDO1 decode, one SDO expedited upload through the client state machine).
//
//   canopen_bench [--benchmark_filter=...]

#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>
#include <vector>

#include "softgrasp/canopen/cia402_drive.hpp"
#include "softgrasp/canopen/master.hpp"
#include "softgrasp/canopen/pdo.hpp"
#include "softgrasp/canopen/sdo_client.hpp"

namespace softgrasp::canopen {
namespace {

constexpr std::size_t kDrives = 7;

std::vector<can::CanFrame> feedback_frames(std::int32_t position) {
  std::vector<can::CanFrame> frames;
  for (std::size_t i = 0; i < kDrives; ++i) {
    const auto node = static_cast<NodeId>(1 + i);
    const auto p = static_cast<std::uint32_t>(position);
    frames.push_back(can::make_frame(
        cob::tpdo(1, node), {0x37, 0x12, static_cast<std::uint8_t>(p), static_cast<std::uint8_t>(p >> 8),
                             static_cast<std::uint8_t>(p >> 16), static_cast<std::uint8_t>(p >> 24)}));
    frames.push_back(can::make_frame(cob::tpdo(2, node), {0x10, 0, 0, 0}));
  }
  return frames;
}

void BM_MasterCycleSevenDrives(benchmark::State& state) {
  std::vector<NodeConfig> nodes(kDrives);
  for (std::size_t i = 0; i < kDrives; ++i) nodes[i].node = static_cast<NodeId>(1 + i);
  Master master(nodes, 0);
  master.request_all(DriveRequest::kEnable);
  const std::vector<can::CanFrame> frames = feedback_frames(1000);
  std::array<std::int32_t, kDrives> targets{};
  targets.fill(1000);
  std::int64_t now = 0;
  for (auto _ : state) {
    now += 1'000'000;
    for (const can::CanFrame& frame : frames) master.process(frame);
    const auto out = master.write_cycle(targets, now);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_MasterCycleSevenDrives);

void BM_Cia402DriveStep(benchmark::State& state) {
  Cia402Drive drive;
  drive.request(DriveRequest::kEnable);
  std::int64_t now = 0;
  for (auto _ : state) {
    now += 1'000'000;
    const DriveCommand command = drive.step(0x1237, 1000, 1001, now);
    benchmark::DoNotOptimize(command);
  }
}
BENCHMARK(BM_Cia402DriveStep);

void BM_DecodeTpdo1(benchmark::State& state) {
  const can::CanFrame frame = feedback_frames(1234).front();
  ArmFeedback feedback;
  for (auto _ : state) {
    benchmark::DoNotOptimize(decode_tpdo1(frame, feedback));
    benchmark::DoNotOptimize(feedback);
  }
}
BENCHMARK(BM_DecodeTpdo1);

void BM_SdoExpeditedUpload(benchmark::State& state) {
  SdoClient client(3, 100'000'000);
  const can::CanFrame response = can::make_frame(0x583, {0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00});
  can::CanFrame request;
  for (auto _ : state) {
    client.start_upload(0x1000, 0, 0);
    client.take_request(request);
    client.on_frame(response);
    benchmark::DoNotOptimize(client.data().data());
  }
}
BENCHMARK(BM_SdoExpeditedUpload);

}  // namespace
}  // namespace softgrasp::canopen
