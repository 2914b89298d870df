#include "target_input.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "softgrasp/cloud/point_cloud_io.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::cli {

TargetInput load_target_input(const fem::Scene& scene, const std::optional<std::filesystem::path>& keypoints,
                              const std::optional<std::filesystem::path>& cloud) {
  if (keypoints.has_value() == cloud.has_value()) {
    throw core::InputError(
        "expected exactly one target: --target-keypoints K.csv (x,y,z,tx,ty,tz per key point) or "
        "--target-cloud "
        "C.ply|.pcd|.xyz");
  }
  TargetInput in;
  if (keypoints) {
    in.target = planner::load_key_point_target(scene, *keypoints);
    return in;
  }
  const cloud::PointCloud pc = cloud::read_point_cloud(*cloud);
  in.target = planner::cloud_target(scene, pc);
  // The cloud as registered (thinned to what the registration uses): the
  // closed loop's Chamfer distances are computed against it at every step.
  in.cloud = in.target.registered_cloud;
  return in;
}

std::string describe_target(const TargetInput& input) {
  const planner::FeatureTarget& t = input.target;
  if (t.kind == planner::TargetKind::kKeyPoints) {
    return fmt::format("{}: {} key point(s) -> {} feature point(s), largest motion {:.4g} m", t.source,
                       t.diagnostics.key_points, t.size(), t.max_displacement());
  }
  return fmt::format(
      "{}: {} cloud points{}, registered in {} iterations ({}), Chamfer {:.4g} -> {:.4g} m; {} feature "
      "points, largest motion {:.4g} m",
      t.source, t.diagnostics.cloud_points,
      t.diagnostics.thinned_from > 0
          ? fmt::format(" (thinned from {}: the registration uses at most {})", t.diagnostics.thinned_from,
                        planner::kMaxRegistrationPoints)
          : std::string(),
      t.diagnostics.registration_iterations, planner::to_string(t.diagnostics.registration_stop),
      t.diagnostics.chamfer_before.distance, t.diagnostics.chamfer_after.distance, t.size(),
      t.max_displacement());
}

std::string tags_text(const std::vector<fem::Tag>& tags) { return fmt::format("{}", fmt::join(tags, ",")); }

}  // namespace softgrasp::cli
