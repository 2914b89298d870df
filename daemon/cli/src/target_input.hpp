#pragma once
// Shared by `plan` and `simulate`: the target given on the command line
// (--target-keypoints K.csv | --target-cloud C.ply|.pcd|.xyz) as a planner
// FeatureTarget, plus the cloud itself (the target shape for Chamfer).

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/planner/targets.hpp"

namespace softgrasp::cli {

struct TargetInput {
  planner::FeatureTarget target;
  /// The target cloud (m, mesh frame) for --target-cloud; empty otherwise.
  Eigen::Matrix3Xd cloud;
  [[nodiscard]] const Eigen::Matrix3Xd* cloud_or_null() const { return cloud.cols() > 0 ? &cloud : nullptr; }
};

/// Exactly one of the two must be set (else core::InputError naming both
/// options). Throws the target pipeline's TargetError for bad files.
[[nodiscard]] TargetInput load_target_input(const fem::Scene& scene,
                                            const std::optional<std::filesystem::path>& keypoints,
                                            const std::optional<std::filesystem::path>& cloud);

/// "key points (N)" / "point cloud (N points, Chamfer a -> b m)".
[[nodiscard]] std::string describe_target(const TargetInput& input);

/// "284" or "12,284": mesh node tags as --grasp takes them.
[[nodiscard]] std::string tags_text(const std::vector<fem::Tag>& tags);

}  // namespace softgrasp::cli
