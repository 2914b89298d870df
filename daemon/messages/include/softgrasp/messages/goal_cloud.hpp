#pragma once
// A target point cloud into a Goal's bounded cloud (kMaxGoalPoints): one
// rule for every sender (softgrasp goal, the tests), so what the daemon
// receives for a given file is always the same. A larger cloud is thinned
// by a fixed stride (every k-th point, deterministic), which keeps its
// coverage of the surface for the daemon's registration.

#include <cstddef>
#include <cstdint>

#include "softgrasp/messages/samples.hpp"

namespace softgrasp::messages {

/// `points`: 3 × n, column i = point i [m] (an Eigen matrix or anything with
/// cols() and col(i).x()/y()/z()). Sets goal.cloud and goal.cloud_count;
/// returns the stride (1: every point kept; n = 0 leaves an empty cloud).
template <class Points>
std::size_t fill_goal_cloud(const Points& points, Goal& goal) noexcept {
  const auto n = static_cast<std::size_t>(points.cols());
  const std::size_t stride = n == 0 ? 1 : (n + kMaxGoalPoints - 1) / kMaxGoalPoints;
  std::uint32_t kept = 0;
  for (std::size_t i = 0; i < n; i += stride) {
    const auto c = points.col(static_cast<decltype(points.cols())>(i));
    goal.cloud[kept++] = {static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z())};
  }
  goal.cloud_count = kept;
  return stride;
}

}  // namespace softgrasp::messages
