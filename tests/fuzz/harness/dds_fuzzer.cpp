// The DDS goal and command conversions (dds::from_wire, dds::goal_problem):
// the input is read as the fields of a received sample, sequences as long
// as the input says (up to a few past the topic's bounds, as a foreign
// writer with other bounds could send), coordinates as raw bits (NaN, Inf,
// denormals). A converted goal's problem text must be clean, and a goal
// without one must survive to_wire/from_wire unchanged.

#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "../fuzz_support.hpp"
#include "softgrasp/dds/conversions.hpp"

namespace {

using namespace softgrasp;

template <class T>
std::uint32_t length(fuzz::ByteReader& in, std::uint32_t bound) {
  return in.take<std::uint16_t>() % (bound + 4);
}

bool same_goal(const messages::Goal& a, const messages::Goal& b) {
  return a.request_id == b.request_id && a.arm_count == b.arm_count &&
         a.key_point_count == b.key_point_count && a.cloud_count == b.cloud_count &&
         std::memcmp(a.method.chars.data(), b.method.chars.data(), a.method.chars.size()) == 0 &&
         std::memcmp(a.key_point_current_m.data(), b.key_point_current_m.data(),
                     a.key_point_count * sizeof(messages::Vec3)) == 0 &&
         std::memcmp(a.key_point_target_m.data(), b.key_point_target_m.data(),
                     a.key_point_count * sizeof(messages::Vec3)) == 0 &&
         std::memcmp(a.cloud.data(), b.cloud.data(), a.cloud_count * sizeof(ipc::CloudPoint)) == 0;
}

void fuzz_goal(fuzz::ByteReader& in) {
  softgrasp_msg_Goal sample{};
  sample.request_id = in.take<std::uint64_t>();
  sample.arm_count = in.take<std::uint32_t>();
  for (char& c : sample.method) c = in.take<char>();
  std::vector<softgrasp_msg_Vec3> current(length<softgrasp_msg_Vec3>(in, messages::kMaxFeatures));
  std::vector<softgrasp_msg_Vec3> target(length<softgrasp_msg_Vec3>(in, messages::kMaxFeatures));
  std::vector<softgrasp_msg_CloudPoint> cloud(length<softgrasp_msg_CloudPoint>(in, messages::kMaxGoalPoints));
  for (auto& v : current) v = {in.take<double>(), in.take<double>(), in.take<double>()};
  for (auto& v : target) v = {in.take<double>(), in.take<double>(), in.take<double>()};
  for (auto& p : cloud) p = {in.take<float>(), in.take<float>(), in.take<float>()};
  const auto bind = [](auto& seq, auto& v) {
    seq._maximum = static_cast<std::uint32_t>(v.size());
    seq._length = static_cast<std::uint32_t>(v.size());
    seq._buffer = v.data();
    seq._release = false;
  };
  bind(sample.key_point_current_m, current);
  bind(sample.key_point_target_m, target);
  bind(sample.cloud, cloud);

  auto goal = std::make_unique<messages::Goal>();
  const bool fits = dds::from_wire(sample, *goal);
  if (goal->key_point_count > messages::kMaxFeatures || goal->cloud_count > messages::kMaxGoalPoints) {
    fuzz::finding("from_wire kept more than the bounds", "goal");
  }
  if (fits && (current.size() != target.size() || current.size() > messages::kMaxFeatures ||
               cloud.size() > messages::kMaxGoalPoints)) {
    fuzz::finding("from_wire said a cut goal fit", "goal");
  }
  const std::string problem = dds::goal_problem(*goal);
  if (!problem.empty()) {
    fuzz::check_message(problem, "");
    return;
  }
  auto wire = std::make_unique<dds::GoalWire>();
  if (!dds::to_wire(*goal, *wire)) fuzz::finding("a received goal did not fit to_wire", "goal");
  auto back = std::make_unique<messages::Goal>();
  if (!dds::from_wire(wire->sample, *back) || !same_goal(*goal, *back)) {
    fuzz::finding("a goal changed on to_wire/from_wire", "goal");
  }
}

void fuzz_command(fuzz::ByteReader& in) {
  softgrasp_msg_Command sample{};
  sample.request_id = in.take<std::uint64_t>();
  // Any 32-bit value, as the wire may carry (written as bytes: a C++ enum
  // value outside the enumerators is undefined behaviour).
  const auto raw_kind = in.take<std::uint32_t>();
  static_assert(sizeof(sample.kind) == sizeof(raw_kind));
  std::memcpy(&sample.kind, &raw_kind, sizeof raw_kind);
  messages::Command command;
  const bool fits = dds::from_wire(sample, command);
  const auto kind = static_cast<std::uint32_t>(command.kind);
  if (kind >= messages::kCommandKindNames.size())
    fuzz::finding("a command kind out of range passed", "command");
  if (!fits && command.kind != messages::CommandKind::kAbort) {
    fuzz::finding("an unknown command kind became a real one", "command");
  }
  if (fits && raw_kind != kind) fuzz::finding("a command kind changed", "command");
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) { return 0; }

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::ByteReader in(data, size);
  // The first byte picks the topic.
  if (in.take<std::uint8_t>() % 2 == 0) {
    fuzz_goal(in);
  } else {
    fuzz_command(in);
  }
  return 0;
}
