// `softgrasp goal --target-keypoints K.csv | --target-cloud C.ply [--arms K]
// [--method M]`: one Goal to the daemon over DDS. The files are parsed by
// the same readers `plan` uses (cloud/key_points, point_cloud_io); the
// daemon maps them onto its scene and answers with a CommandReply carrying
// the goal's request id (docs/daemon.md, "Goals"). Exit 0 accepted,
// kExitFailed rejected (the reason printed), kExitTimeout if no daemon
// matched or no answer came within --timeout.

#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "dds_request.hpp"
#include "softgrasp/cloud/key_points.hpp"
#include "softgrasp/cloud/point_cloud_io.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/dds/endpoint.hpp"
#include "softgrasp/dds/errors.hpp"
#include "softgrasp/dds/sample_text.hpp"
#include "softgrasp/messages/goal_cloud.hpp"

namespace softgrasp::cli {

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
  try {
    auto goal = std::make_unique<messages::Goal>();
    fill_goal(options, *goal);
    goal->request_id = dds::new_request_id();
    // Only what was asked: the daemon resolves auto (and its default) by
    // its scene, and its reply names the method it will run.
    const std::string method = options.method ? std::string(planner::to_string(*options.method))
                                              : std::string("the daemon's default (control.default_method)");
    const std::string what = goal->key_point_count > 0 ? fmt::format("{} key point(s)", goal->key_point_count)
                                                       : fmt::format("{} cloud point(s)", goal->cloud_count);
    int code = kExitOk;
    const auto reply =
        request_reply<dds::GoalTopic>(options.dds, options.timeout_s, "goal", "the goal", *goal, code, [&] {
          fmt::print("goal {} sent: {}, {} arm(s), requested method: {}\n", goal->request_id, what,
                     goal->arm_count, method);
          std::fflush(stdout);
        });
    if (!reply) return code;
    fmt::print("goal {} {}: {}\n", goal->request_id, reply->accepted ? "accepted" : "rejected",
               text_of(reply->reason));
    return reply->accepted ? kExitOk : kExitFailed;
  } catch (...) {
    return report_exception("goal");
  }
}

}  // namespace softgrasp::cli
