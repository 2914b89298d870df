#include "feature_estimator.hpp"

#include <algorithm>
#include <cmath>

#include "cycle_math.hpp"

namespace softgrasp::loop::detail {

FeatureEstimator::FeatureEstimator(std::vector<fem::ConstraintPoint> points, std::vector<std::uint32_t> ids,
                                   const Eigen::Vector3d& mesh_to_cell_m)
    : points_(std::move(points)), ids_(std::move(ids)), mesh_to_cell_m_(mesh_to_cell_m) {
  for (std::size_t i = 0; i < ids_.size(); ++i) id_to_feature_.emplace_back(ids_[i], static_cast<int>(i));
  std::sort(id_to_feature_.begin(), id_to_feature_.end());
  const Eigen::Index nf = 3 * static_cast<Eigen::Index>(points_.size());
  target_ = Eigen::VectorXd::Zero(nf);
  measured_ = Eigen::VectorXd::Zero(nf);
  model_at_measurement_ = Eigen::VectorXd::Zero(nf);
  measured_valid_.assign(points_.size(), 0);
}

bool FeatureEstimator::take_frame(const ipc::KeyPointObservation& obs,
                                  const Eigen::Matrix3Xd& positions) noexcept {
  if (have_frame_ && obs.frame_id == last_frame_id_) return false;
  have_frame_ = true;
  last_frame_id_ = obs.frame_id;
  const std::uint32_t count = std::min(obs.count, ipc::KeyPointObservation::kMaxKeyPoints);
  for (std::uint32_t k = 0; k < count; ++k) {
    const ipc::KeyPoint& kp = obs.key_points[k];
    if (kp.valid == 0) continue;
    const auto it = std::lower_bound(id_to_feature_.begin(), id_to_feature_.end(), std::make_pair(kp.id, -1));
    if (it == id_to_feature_.end() || it->first != kp.id) continue;
    const int i = it->second;
    measured_.segment<3>(3 * i) = to_eigen(kp.position_m) - mesh_to_cell_m_;
    model_at_measurement_.segment<3>(3 * i) = points_[static_cast<std::size_t>(i)].position(positions);
    measured_valid_[static_cast<std::size_t>(i)] = 1;
  }
  return true;
}

void FeatureEstimator::update_measured_error() noexcept {
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    if (measured_valid_[i] == 0) continue;
    const auto k = static_cast<Eigen::Index>(3 * i);
    sum += (measured_.segment<3>(k) - target_.segment<3>(k)).squaredNorm();
    ++n;
  }
  if (n > 0) measured_rms_ = std::sqrt(sum / n);
}

void FeatureEstimator::forget_measurements() noexcept {
  std::fill(measured_valid_.begin(), measured_valid_.end(), std::uint8_t{0});
}

void FeatureEstimator::set_target(const messages::Goal& goal) noexcept {
  for (std::size_t i = 0; i < points_.size(); ++i) {
    target_.segment<3>(static_cast<Eigen::Index>(3 * i)) =
        to_eigen(goal.key_point_target_m[i]) - mesh_to_cell_m_;
  }
  measured_rms_ = -1.0;
}

void FeatureEstimator::error(const Eigen::Matrix3Xd& positions, Eigen::VectorXd& e) const noexcept {
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(3 * i);
    const Eigen::Vector3d model_now = points_[i].position(positions);
    const Eigen::Vector3d estimate =
        measured_valid_[i] != 0
            ? Eigen::Vector3d(measured_.segment<3>(k) + model_now - model_at_measurement_.segment<3>(k))
            : model_now;
    e.segment<3>(k) = target_.segment<3>(k) - estimate;
  }
}

void FeatureEstimator::fill(messages::TissueState& st, const Eigen::Matrix3Xd& positions) const noexcept {
  st.feature_count = static_cast<std::uint32_t>(points_.size());
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(3 * i);
    const Eigen::Vector3d p =
        measured_valid_[i] != 0 ? Eigen::Vector3d(measured_.segment<3>(k)) : points_[i].position(positions);
    st.feature_positions_m[i] = to_vec3(p + mesh_to_cell_m_);
    st.feature_targets_m[i] = to_vec3(Eigen::Vector3d(target_.segment<3>(k)) + mesh_to_cell_m_);
  }
  st.feature_error_m = measured_rms_ >= 0.0 ? measured_rms_ : 0.0;
  st.shape_error_m2 = st.feature_error_m * st.feature_error_m;  // e_s = e_f / n_f (eq. 15)
}

}  // namespace softgrasp::loop::detail
