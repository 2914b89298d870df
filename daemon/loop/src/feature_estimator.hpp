#pragma once
// FeatureEstimator: where the features are between camera frames. The camera
// runs at ~30 Hz and the loop at up to 1 kHz; acting on the last frame alone
// would repeat the same error ~30 times and overshoot. So the estimate of a
// feature is its last valid measurement moved by what the controller's model
// predicts it moved since (the model's feature position now minus at the
// measurement: eq. 9 between frames); a feature never seen valid uses the
// model's position. It also holds the goal δ_f^r and the measured RMS error
// (from measurements only: convergence is judged on what the camera saw).
// Mesh frame inside; the cell frame (mesh + mesh_to_cell) at the edges.
// Allocation-free, noexcept after construction.

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "softgrasp/fem/compliance.hpp"
#include "softgrasp/ipc/payloads.hpp"
#include "softgrasp/messages/samples.hpp"

namespace softgrasp::loop::detail {

class FeatureEstimator {
 public:
  /// `points` at the feature nodes, `ids` their mesh node tags (the camera's
  /// key-point ids, unique: checked by the cycle's setup); `mesh_to_cell_m`
  /// the cell-frame position of the mesh origin [m].
  FeatureEstimator(std::vector<fem::ConstraintPoint> points, std::vector<std::uint32_t> ids,
                   const Eigen::Vector3d& mesh_to_cell_m);

  [[nodiscard]] int size() const noexcept { return static_cast<int>(points_.size()); }
  [[nodiscard]] const std::vector<fem::ConstraintPoint>& points() const noexcept { return points_; }
  [[nodiscard]] std::span<const std::uint32_t> ids() const noexcept { return ids_; }

  /// Takes the valid key points of `obs` if it is a new frame, each with the
  /// model's position of its feature now (`positions`, mesh frame). True if
  /// it was a new frame.
  bool take_frame(const ipc::KeyPointObservation& obs, const Eigen::Matrix3Xd& positions) noexcept;
  /// RMS over the features measured so far of measurement − target [m].
  void update_measured_error() noexcept;
  [[nodiscard]] double measured_rms() const noexcept { return measured_rms_; }
  /// The model was reset: the measurements no longer match its positions.
  void forget_measurements() noexcept;

  /// The goal's key-point targets (cell frame, feature order); the measured
  /// error starts again (-1: none yet).
  void set_target(const messages::Goal& goal) noexcept;

  /// e = δ_f^r − δ̂_f (3 n_f, mesh frame [m]) at the model's `positions`.
  void error(const Eigen::Matrix3Xd& positions, Eigen::VectorXd& e) const noexcept;

  /// Feature positions (measured, else the model's) and targets, cell frame.
  void fill(messages::TissueState& state, const Eigen::Matrix3Xd& positions) const noexcept;

 private:
  std::vector<fem::ConstraintPoint> points_;
  std::vector<std::uint32_t> ids_;
  std::vector<std::pair<std::uint32_t, int>> id_to_feature_;  // sorted by id
  Eigen::Vector3d mesh_to_cell_m_;
  Eigen::VectorXd target_;                // δ_f^r, 3 n_f (mesh frame)
  Eigen::VectorXd measured_;              // last valid measurement per feature, 3 n_f (mesh frame)
  Eigen::VectorXd model_at_measurement_;  // model's feature positions when it was measured
  std::vector<std::uint8_t> measured_valid_;
  std::uint64_t last_frame_id_ = 0;
  bool have_frame_ = false;
  double measured_rms_ = -1.0;
};

}  // namespace softgrasp::loop::detail
