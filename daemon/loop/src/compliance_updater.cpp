#include "softgrasp/loop/compliance_updater.hpp"

#include <chrono>
#include <utility>

#include "softgrasp/core/error.hpp"

namespace softgrasp::loop {

ComplianceUpdater::ComplianceUpdater(ComplianceLink link, UpdaterOptions options)
    : link_(std::move(link)), options_(std::move(options)) {
  if (link_.model == nullptr || link_.configurations == nullptr || link_.snapshots == nullptr) {
    throw core::InputError("ComplianceUpdater: the link is incomplete (use ControlCycle::compliance_link())");
  }
  engine_ = std::make_unique<ComplianceEngine>(*link_.model, link_.features, link_.grasps);
}

ComplianceUpdater::~ComplianceUpdater() { stop(); }

void ComplianceUpdater::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] { run_(); });
}

void ComplianceUpdater::stop() noexcept {
  running_.store(false);
  if (thread_.joinable()) thread_.join();
}

bool ComplianceUpdater::run_once() noexcept {
  if (!link_.configurations->update()) return false;
  const ModelConfiguration& config = link_.configurations->front();
  ComplianceSnapshot& out = link_.snapshots->back();
  const fem::StepStatus status = engine_->compute(config, out);
  last_status_.store(status, std::memory_order_relaxed);
  if (status != fem::StepStatus::kOk) {
    // Not published: the loop keeps the last good snapshot, whose age then
    // grows until the cycle holds (CycleConfig::max_compliance_age_s).
    failures_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  link_.snapshots->publish();
  published_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

void ComplianceUpdater::run_() noexcept {
  if (options_.on_thread_start) options_.on_thread_start();
  const auto idle = std::chrono::duration<double>(options_.idle_sleep_s);
  while (running_.load(std::memory_order_relaxed)) {
    if (!run_once()) std::this_thread::sleep_for(idle);
  }
}

}  // namespace softgrasp::loop
