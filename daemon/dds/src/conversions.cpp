#include "softgrasp/dds/conversions.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string_view>
#include <utility>

namespace softgrasp::dds {

namespace {

template <class Seq, class Elem, std::size_t N>
void bind(Seq& seq, std::array<Elem, N>& storage) noexcept {
  seq._maximum = static_cast<std::uint32_t>(N);
  seq._length = 0;
  seq._buffer = storage.data();
  seq._release = false;
}

// Clamps `count` to `bound`; clears `fits` if it had to.
std::uint32_t clamp_count(std::uint32_t count, std::uint32_t bound, bool& fits) noexcept {
  if (count > bound) {
    fits = false;
    return bound;
  }
  return count;
}

softgrasp_msg_Vec3 to_c(const messages::Vec3& v) noexcept { return {v.x, v.y, v.z}; }
messages::Vec3 from_c(const softgrasp_msg_Vec3& v) noexcept { return {v.x, v.y, v.z}; }

void copy_text(const messages::BoundedText& in, softgrasp_msg_Text& out) noexcept {
  std::memcpy(out, in.chars.data(), sizeof(out));
  out[sizeof(out) - 1] = '\0';  // a sample without its NUL still goes out terminated
}
void copy_text(const softgrasp_msg_Text& in, messages::BoundedText& out) noexcept {
  std::memcpy(out.chars.data(), in, out.chars.size());
  out.chars.back() = '\0';
}

template <class CEnum, class MEnum>
CEnum enum_to_c(MEnum value, std::uint32_t count, bool& fits) noexcept {
  const auto v = static_cast<std::uint32_t>(value);
  if (v >= count) {
    fits = false;
    return static_cast<CEnum>(count - 1);
  }
  return static_cast<CEnum>(v);
}
// A received C enum may hold any 32-bit value (the wire carries an integer);
// loading one outside the enumerators as the enum type is undefined
// behaviour in C++, so its bytes are read as an integer.
template <class MEnum, class CEnum>
MEnum enum_from_c(const CEnum& value, std::uint32_t count, MEnum fallback, bool& fits) noexcept {
  static_assert(sizeof(CEnum) == sizeof(std::uint32_t));
  std::uint32_t v = 0;
  std::memcpy(&v, &value, sizeof v);
  if (v >= count) {
    fits = false;
    return fallback;
  }
  return static_cast<MEnum>(v);
}

constexpr std::uint32_t kModeCount = 8;
constexpr std::uint32_t kHealthStateCount = 4;
constexpr std::uint32_t kCommandKindCount = 7;

}  // namespace

TissueStateWire::TissueStateWire() {
  bind(sample.feature_positions_m, positions);
  bind(sample.feature_targets_m, targets);
  bind(sample.grasp_nodes, grasp_nodes);
  bind(sample.last_command_m, last_command);
}

GraspPlanWire::GraspPlanWire() {
  bind(sample.chosen_nodes, chosen_nodes);
  bind(sample.ranking, ranking);
  for (std::size_t i = 0; i < ranking.size(); ++i) bind(ranking[i].nodes, ranking_nodes[i]);
}

GoalWire::GoalWire() {
  bind(sample.key_point_current_m, current);
  bind(sample.key_point_target_m, target);
  bind(sample.cloud, cloud);
}

// ---- outbound --------------------------------------------------------------

bool to_wire(const messages::TissueState& in, TissueStateWire& out) noexcept {
  bool fits = true;
  auto& s = out.sample;
  s.time_ns = in.time_ns;
  s.step = in.step;
  s.mode = enum_to_c<softgrasp_msg_Mode>(in.mode, kModeCount, fits);
  const std::uint32_t n = clamp_count(in.feature_count, messages::kMaxFeatures, fits);
  for (std::uint32_t i = 0; i < n; ++i) {
    out.positions[i] = to_c(in.feature_positions_m[i]);
    out.targets[i] = to_c(in.feature_targets_m[i]);
  }
  s.feature_positions_m._length = n;
  s.feature_targets_m._length = n;
  s.feature_error_m = in.feature_error_m;
  s.shape_error_m2 = in.shape_error_m2;
  s.chamfer_m = in.chamfer_m;
  const std::uint32_t arms = clamp_count(in.arm_count, messages::kMaxArms, fits);
  for (std::uint32_t i = 0; i < arms; ++i) {
    out.grasp_nodes[i] = in.grasp_nodes[i];
    out.last_command[i] = to_c(in.last_command_m[i]);
  }
  s.grasp_nodes._length = arms;
  s.last_command_m._length = arms;
  s.compliance_age_s = in.compliance_age_s;
  return fits;
}

bool to_wire(const messages::GraspPlan& in, GraspPlanWire& out) noexcept {
  bool fits = true;
  auto& s = out.sample;
  s.time_ns = in.time_ns;
  s.request_id = in.request_id;
  copy_text(in.method, s.method);
  const std::uint32_t arms = clamp_count(in.arm_count, messages::kMaxArms, fits);
  for (std::uint32_t i = 0; i < arms; ++i) out.chosen_nodes[i] = in.chosen_nodes[i];
  s.chosen_nodes._length = arms;
  const std::uint32_t n = clamp_count(in.ranking_count, messages::kMaxRanking, fits);
  for (std::uint32_t r = 0; r < n; ++r) {
    for (std::uint32_t a = 0; a < arms; ++a) out.ranking_nodes[r][a] = in.ranking[r].nodes[a];
    out.ranking[r].nodes._length = arms;
    out.ranking[r].predicted_error = in.ranking[r].predicted_error;
  }
  s.ranking._length = n;
  s.compliance_ms = in.compliance_ms;
  s.selection_ms = in.selection_ms;
  s.total_ms = in.total_ms;
  return fits;
}

bool to_wire(const messages::Goal& in, GoalWire& out) noexcept {
  bool fits = true;
  auto& s = out.sample;
  s.request_id = in.request_id;
  s.arm_count = in.arm_count;
  copy_text(in.method, s.method);
  const std::uint32_t n = clamp_count(in.key_point_count, messages::kMaxFeatures, fits);
  for (std::uint32_t i = 0; i < n; ++i) {
    out.current[i] = to_c(in.key_point_current_m[i]);
    out.target[i] = to_c(in.key_point_target_m[i]);
  }
  s.key_point_current_m._length = n;
  s.key_point_target_m._length = n;
  const std::uint32_t c = clamp_count(in.cloud_count, messages::kMaxGoalPoints, fits);
  for (std::uint32_t i = 0; i < c; ++i) out.cloud[i] = {in.cloud[i].x_m, in.cloud[i].y_m, in.cloud[i].z_m};
  s.cloud._length = c;
  return fits;
}

bool to_wire(const messages::ModeTransition& in, ModeTransitionWire& out) noexcept {
  bool fits = true;
  out.sample.time_ns = in.time_ns;
  out.sample.from_mode = enum_to_c<softgrasp_msg_Mode>(in.from, kModeCount, fits);
  out.sample.to_mode = enum_to_c<softgrasp_msg_Mode>(in.to, kModeCount, fits);
  copy_text(in.reason, out.sample.reason);
  return fits;
}

bool to_wire(const messages::LoopStatistics& in, LoopStatisticsWire& out) noexcept {
  auto& s = out.sample;
  s.time_ns = in.time_ns;
  s.period_s = in.period_s;
  s.steps = in.steps;
  s.overruns = in.overruns;
  s.exec_p50_s = in.exec_p50_s;
  s.exec_p99_s = in.exec_p99_s;
  s.exec_max_s = in.exec_max_s;
  s.lateness_p50_s = in.lateness_p50_s;
  s.lateness_p99_s = in.lateness_p99_s;
  s.lateness_max_s = in.lateness_max_s;
  return true;
}

bool to_wire(const messages::Health& in, HealthWire& out) noexcept {
  bool fits = true;
  out.sample.time_ns = in.time_ns;
  copy_text(in.component, out.sample.component);
  out.sample.state = enum_to_c<softgrasp_msg_HealthState>(in.state, kHealthStateCount, fits);
  out.sample.fault_codes = in.fault_codes;
  copy_text(in.text, out.sample.text);
  return fits;
}

bool to_wire(const messages::Command& in, CommandWire& out) noexcept {
  bool fits = true;
  out.sample.request_id = in.request_id;
  out.sample.kind = enum_to_c<softgrasp_msg_CommandKind>(in.kind, kCommandKindCount, fits);
  return fits;
}

bool to_wire(const messages::CommandReply& in, CommandReplyWire& out) noexcept {
  out.sample.request_id = in.request_id;
  out.sample.accepted = in.accepted;
  copy_text(in.reason, out.sample.reason);
  return true;
}

// ---- inbound ---------------------------------------------------------------

bool from_wire(const softgrasp_msg_TissueState& in, messages::TissueState& out) noexcept {
  bool fits = true;
  out.time_ns = in.time_ns;
  out.step = in.step;
  out.mode = enum_from_c(in.mode, kModeCount, messages::Mode::kFault, fits);
  if (in.feature_positions_m._length != in.feature_targets_m._length) fits = false;
  const std::uint32_t n = clamp_count(std::min(in.feature_positions_m._length, in.feature_targets_m._length),
                                      messages::kMaxFeatures, fits);
  for (std::uint32_t i = 0; i < n; ++i) {
    out.feature_positions_m[i] = from_c(in.feature_positions_m._buffer[i]);
    out.feature_targets_m[i] = from_c(in.feature_targets_m._buffer[i]);
  }
  out.feature_count = n;
  out.feature_error_m = in.feature_error_m;
  out.shape_error_m2 = in.shape_error_m2;
  out.chamfer_m = in.chamfer_m;
  if (in.grasp_nodes._length != in.last_command_m._length) fits = false;
  const std::uint32_t arms =
      clamp_count(std::min(in.grasp_nodes._length, in.last_command_m._length), messages::kMaxArms, fits);
  for (std::uint32_t i = 0; i < arms; ++i) {
    out.grasp_nodes[i] = in.grasp_nodes._buffer[i];
    out.last_command_m[i] = from_c(in.last_command_m._buffer[i]);
  }
  out.arm_count = arms;
  out.compliance_age_s = in.compliance_age_s;
  return fits;
}

bool from_wire(const softgrasp_msg_GraspPlan& in, messages::GraspPlan& out) noexcept {
  bool fits = true;
  out.time_ns = in.time_ns;
  out.request_id = in.request_id;
  copy_text(in.method, out.method);
  const std::uint32_t arms = clamp_count(in.chosen_nodes._length, messages::kMaxArms, fits);
  for (std::uint32_t i = 0; i < arms; ++i) out.chosen_nodes[i] = in.chosen_nodes._buffer[i];
  out.arm_count = arms;
  const std::uint32_t n = clamp_count(in.ranking._length, messages::kMaxRanking, fits);
  for (std::uint32_t r = 0; r < n; ++r) {
    const auto& e = in.ranking._buffer[r];
    const std::uint32_t k = clamp_count(e.nodes._length, messages::kMaxArms, fits);
    out.ranking[r].nodes = {};
    for (std::uint32_t a = 0; a < k; ++a) out.ranking[r].nodes[a] = e.nodes._buffer[a];
    out.ranking[r].predicted_error = e.predicted_error;
  }
  out.ranking_count = n;
  out.compliance_ms = in.compliance_ms;
  out.selection_ms = in.selection_ms;
  out.total_ms = in.total_ms;
  return fits;
}

bool from_wire(const softgrasp_msg_Goal& in, messages::Goal& out) noexcept {
  bool fits = true;
  out.request_id = in.request_id;
  out.arm_count = in.arm_count;
  copy_text(in.method, out.method);
  if (in.key_point_current_m._length != in.key_point_target_m._length) fits = false;
  const std::uint32_t n = clamp_count(std::min(in.key_point_current_m._length, in.key_point_target_m._length),
                                      messages::kMaxFeatures, fits);
  for (std::uint32_t i = 0; i < n; ++i) {
    out.key_point_current_m[i] = from_c(in.key_point_current_m._buffer[i]);
    out.key_point_target_m[i] = from_c(in.key_point_target_m._buffer[i]);
  }
  out.key_point_count = n;
  const std::uint32_t c = clamp_count(in.cloud._length, messages::kMaxGoalPoints, fits);
  for (std::uint32_t i = 0; i < c; ++i)
    out.cloud[i] = {in.cloud._buffer[i].x, in.cloud._buffer[i].y, in.cloud._buffer[i].z};
  out.cloud_count = c;
  return fits;
}

bool from_wire(const softgrasp_msg_ModeTransition& in, messages::ModeTransition& out) noexcept {
  bool fits = true;
  out.time_ns = in.time_ns;
  out.from = enum_from_c(in.from_mode, kModeCount, messages::Mode::kFault, fits);
  out.to = enum_from_c(in.to_mode, kModeCount, messages::Mode::kFault, fits);
  copy_text(in.reason, out.reason);
  return fits;
}

bool from_wire(const softgrasp_msg_LoopStatistics& in, messages::LoopStatistics& out) noexcept {
  out.time_ns = in.time_ns;
  out.period_s = in.period_s;
  out.steps = in.steps;
  out.overruns = in.overruns;
  out.exec_p50_s = in.exec_p50_s;
  out.exec_p99_s = in.exec_p99_s;
  out.exec_max_s = in.exec_max_s;
  out.lateness_p50_s = in.lateness_p50_s;
  out.lateness_p99_s = in.lateness_p99_s;
  out.lateness_max_s = in.lateness_max_s;
  return true;
}

bool from_wire(const softgrasp_msg_Health& in, messages::Health& out) noexcept {
  bool fits = true;
  out.time_ns = in.time_ns;
  copy_text(in.component, out.component);
  out.state = enum_from_c(in.state, kHealthStateCount, messages::HealthState::kError, fits);
  out.fault_codes = in.fault_codes;
  copy_text(in.text, out.text);
  return fits;
}

bool from_wire(const softgrasp_msg_Command& in, messages::Command& out) noexcept {
  bool fits = true;
  out.request_id = in.request_id;
  // An unknown command kind must not become a real one: kAbort is the
  // closest safe meaning, and `false` lets the caller reject it instead.
  out.kind = enum_from_c(in.kind, kCommandKindCount, messages::CommandKind::kAbort, fits);
  return fits;
}

bool from_wire(const softgrasp_msg_CommandReply& in, messages::CommandReply& out) noexcept {
  out.request_id = in.request_id;
  out.accepted = in.accepted;
  copy_text(in.reason, out.reason);
  return true;
}

namespace {

/// "NaN", "inf" or "-inf" for a non-finite value; "" for a finite one.
template <class T>
std::string_view non_finite_name(T v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return {};
}

/// "<field>[i].<axis> is NaN" for the first non-finite coordinate of a Vec3 / CloudPoint.
template <class Point>
std::string first_non_finite(std::string_view field, const Point* points, std::uint32_t count,
                             std::array<std::string_view, 3> axes) {
  for (std::uint32_t i = 0; i < count; ++i) {
    const auto& p = points[i];
    const std::array<double, 3> v = [&p]() -> std::array<double, 3> {
      if constexpr (requires { p.x_m; }) {
        return {p.x_m, p.y_m, p.z_m};
      } else {
        return {p.x, p.y, p.z};
      }
    }();
    for (std::size_t a = 0; a < 3; ++a) {
      if (const std::string_view what = non_finite_name(v[a]); !what.empty()) {
        return fmt::format("{}[{}].{} is {}", field, i, axes[a], what);
      }
    }
  }
  return {};
}

}  // namespace

std::string goal_problem(const messages::Goal& goal) {
  if (goal.key_point_count > messages::kMaxFeatures) {
    return fmt::format("{} key points, more than the {} a goal carries", goal.key_point_count,
                       messages::kMaxFeatures);
  }
  if (goal.cloud_count > messages::kMaxGoalPoints) {
    return fmt::format("{} cloud points, more than the {} a goal carries", goal.cloud_count,
                       messages::kMaxGoalPoints);
  }
  static constexpr std::array<std::string_view, 3> kAxes{"x", "y", "z"};
  // The IDL's names (idl/softgrasp.idl, struct Goal), what a sender sees.
  for (const auto& [field, points] : {std::pair{"key_point_current_m", goal.key_point_current_m.data()},
                                      std::pair{"key_point_target_m", goal.key_point_target_m.data()}}) {
    if (std::string why = first_non_finite(field, points, goal.key_point_count, kAxes); !why.empty())
      return why;
  }
  return first_non_finite("cloud", goal.cloud.data(), goal.cloud_count, kAxes);
}

}  // namespace softgrasp::dds
