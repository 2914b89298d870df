#include "controller_model.hpp"

#include <string>

#include "softgrasp/core/error.hpp"

namespace softgrasp::loop::detail {

ControllerModel::ControllerModel(const fem::Scene& scene, const std::vector<fem::ConstraintPoint>& features,
                                 const std::vector<fem::ConstraintPoint>& grasps, bool asynchronous,
                                 int sync_every_ticks)
    : asynchronous_(asynchronous), sync_every_ticks_(sync_every_ticks) {
  model_ = std::make_unique<fem::Model>(scene.mesh, scene.material, scene.fixed_nodes);
  engine_ = std::make_unique<ComplianceEngine>(*model_, features, grasps);
  engine_->size(sync_snapshot_);
  engine_->size(sync_config_);
  const fem::StepStatus st = engine_->compute(sync_config_, sync_snapshot_);
  if (st != fem::StepStatus::kOk) {
    throw core::InputError("loop config: the controller's model at rest: compliance failed: " +
                           std::string(fem::to_string(st)));
  }
  configurations_ =
      std::make_unique<ConfigurationExchange>([this](ModelConfiguration& m) { engine_->size(m); });
  snapshots_ = std::make_unique<SnapshotExchange>([this](ComplianceSnapshot& m) { m = sync_snapshot_; });
  snapshot_ = asynchronous_ ? &snapshots_->front() : &sync_snapshot_;
  positions_ = model_->mesh().nodes;
  dx_ = Eigen::VectorXd::Zero(model_->num_dofs());
}

ComplianceLink ControllerModel::link(const std::vector<fem::ConstraintPoint>& features,
                                     const std::vector<fem::ConstraintPoint>& grasps) {
  return ComplianceLink{model_.get(), features, grasps, configurations_.get(), snapshots_.get()};
}

bool ControllerModel::take_newest() noexcept {
  if (!asynchronous_ || !snapshots_->update()) return false;
  snapshot_ = &snapshots_->front();
  return true;
}

fem::StepStatus ControllerModel::refresh(std::int64_t now_ns, std::uint64_t tick, bool& updated) noexcept {
  updated = false;
  if (asynchronous_) return fem::StepStatus::kOk;
  if (++ticks_since_update_ < sync_every_ticks_) return fem::StepStatus::kOk;
  ticks_since_update_ = 0;
  sync_config_.positions = positions_;
  sync_config_.time_ns = now_ns;
  sync_config_.tick = tick;
  updated = true;
  return engine_->compute(sync_config_, sync_snapshot_);
}

void ControllerModel::apply_force_increment(const Eigen::VectorXd& delta_lambda, std::int64_t now_ns,
                                            std::uint64_t tick) noexcept {
  dx_.noalias() = snapshot_->response_t.transpose() * delta_lambda;
  fem::scatter_add_free(*model_, dx_, 1.0, positions_);
  if (asynchronous_) publish(now_ns, tick);
}

void ControllerModel::reset(std::int64_t now_ns, std::uint64_t tick) noexcept {
  positions_ = model_->mesh().nodes;
  if (!asynchronous_) {
    sync_config_.positions = positions_;
    sync_config_.time_ns = now_ns;
    sync_config_.tick = tick;
    (void)engine_->compute(sync_config_, sync_snapshot_);  // at rest: as at construction, which succeeded
    ticks_since_update_ = 0;
  } else {
    publish(now_ns, tick);
  }
}

void ControllerModel::publish(std::int64_t now_ns, std::uint64_t tick) noexcept {
  ModelConfiguration& c = configurations_->back();
  c.positions = positions_;
  c.time_ns = now_ns;
  c.tick = tick;
  configurations_->publish();
  last_published_config_tick_ = tick;
}

}  // namespace softgrasp::loop::detail
