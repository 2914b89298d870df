// `softgrasp goal --target-keypoints K.csv | --target-cloud C.ply [--arms K]
// [--method M]`: one Goal to the daemon over DDS. The files are parsed by
// the same planner readers `plan` uses (planner/key_points, point_cloud_io);
// the daemon maps them onto its scene. Waits (bounded by --timeout) until a
// daemon matched and acknowledged the reliable sample.

#include <fmt/format.h>

#include <memory>

#include "commands.hpp"
#include "softgrasp/cloud/key_points.hpp"
#include "softgrasp/cloud/point_cloud_io.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/dds/endpoint.hpp"
#include "softgrasp/dds/errors.hpp"
#include "softgrasp/dds/sample_text.hpp"
#include "softgrasp/messages/goal_cloud.hpp"

namespace softgrasp::cli {

using dds::seconds;
using dds::set_text;
using dds::text_of;

namespace {

// Throws core::InputError naming the file and the bound.
void fill_goal(const GoalOptions& options, messages::Goal& goal) {
  if (options.target_keypoints.has_value() == options.target_cloud.has_value()) {
    throw core::InputError(
        "expected exactly one target: --target-keypoints K.csv (x,y,z,tx,ty,tz per key point) or "
        "--target-cloud "
        "C.ply|.pcd|.xyz");
  }
  if (options.arms < 1 || options.arms > static_cast<int>(messages::kMaxArms)) {
    throw core::InputError(fmt::format("--arms {}: expected 1..{}", options.arms, messages::kMaxArms));
  }
  goal.arm_count = static_cast<std::uint32_t>(options.arms);
  // No method: the daemon takes its control.default_method.
  set_text(goal.method, options.method ? planner::to_string(*options.method) : std::string_view{});
  if (options.target_keypoints) {
    const auto points = cloud::read_key_points(*options.target_keypoints);
    if (points.empty())
      throw core::InputError(fmt::format("{}: no key points", options.target_keypoints->string()));
    if (points.size() > messages::kMaxFeatures) {
      throw core::InputError(fmt::format("{}: {} key points, the goal topic carries at most {}",
                                         options.target_keypoints->string(), points.size(),
                                         messages::kMaxFeatures));
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
      goal.key_point_current_m[i] = {points[i].current.x(), points[i].current.y(), points[i].current.z()};
      goal.key_point_target_m[i] = {points[i].target.x(), points[i].target.y(), points[i].target.z()};
    }
    goal.key_point_count = static_cast<std::uint32_t>(points.size());
    return;
  }
  const cloud::PointCloud cloud = cloud::read_point_cloud(*options.target_cloud);
  const auto n = static_cast<std::size_t>(cloud.points.cols());
  if (n == 0) throw core::InputError(fmt::format("{}: no points", options.target_cloud->string()));
  // The goal topic is bounded (kMaxGoalPoints): messages::fill_goal_cloud thins by a fixed stride.
  const std::size_t stride = messages::fill_goal_cloud(cloud.points, goal);
  const std::uint32_t kept = goal.cloud_count;
  if (stride > 1) {
    fmt::print(stderr,
               "softgrasp goal: {}: {} points thinned to {} (stride {}) for the goal topic's bound of {}\n",
               options.target_cloud->string(), n, kept, stride, messages::kMaxGoalPoints);
  }
}

}  // namespace

int run_goal(const GoalOptions& options) {
  auto goal = std::make_unique<messages::Goal>();
  try {
    fill_goal(options, *goal);
  } catch (...) {
    return report_exception("goal");
  }
  goal->request_id = dds::new_request_id();
  try {
    const auto until = std::chrono::steady_clock::now() + seconds(options.timeout_s);
    const dds::Participant participant(dds::ParticipantSettings{options.dds.config, options.dds.domain});
    dds::Writer<dds::GoalTopic> goals(participant, options.dds.prefix);
    if (!goals.wait_for_readers(1, until - std::chrono::steady_clock::now())) {
      fmt::print(stderr, "softgrasp goal: no daemon on '{}' within {} s ({})\n", goals.name(),
                 options.timeout_s, participant.config_source());
      return kExitTimeout;
    }
    if (const dds_return_t rc = goals.write(*goal); rc != DDS_RETCODE_OK) {
      fmt::print(stderr, "softgrasp goal: writing the goal failed: {}\n", dds::retcode_text(rc));
      return kExitFailed;
    }
    if (!goals.wait_for_acks(until - std::chrono::steady_clock::now())) {
      fmt::print(stderr, "softgrasp goal: the daemon did not acknowledge the goal within {} s\n",
                 options.timeout_s);
      return kExitTimeout;
    }
    const std::string_view method =
        options.method ? planner::to_string(*options.method) : std::string_view("the daemon's default");
    if (goal->key_point_count > 0) {
      fmt::print("goal {} sent: {} key point(s), {} arm(s), method {}\n", goal->request_id,
                 goal->key_point_count, goal->arm_count, method);
    } else {
      fmt::print("goal {} sent: {} cloud point(s), {} arm(s), method {}\n", goal->request_id,
                 goal->cloud_count, goal->arm_count, method);
    }
    return kExitOk;
  } catch (...) {
    return report_exception("goal");
  }
}

}  // namespace softgrasp::cli
