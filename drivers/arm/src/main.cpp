// softgrasp-arm: the CAN-bus arm and gripper driver of one arm (docs/arm.md).
//
//   softgrasp-arm --config config/arms/mock_arm.yaml                  # run until SIGTERM / SIGINT
//   softgrasp-arm --config arm.yaml --check-config                    # validate, touch nothing
//   softgrasp-arm --config arm.yaml --duration 60 --log-level debug   # stop by itself

#include <fmt/format.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>

#include "arm_driver.hpp"
#include "exit_codes.hpp"
#include "softgrasp/arm/arm_config_loader.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/ipc/errors.hpp"
#include "softgrasp/kinematics/arm_model.hpp"
#include "softgrasp/rt/realtime.hpp"
#include "softgrasp/rt/shutdown_signals.hpp"

namespace {

using namespace softgrasp;

/// Inside a catch: the message and the exit code of the exception's branch.
int report_failure(const char* what_failed) noexcept {
  try {
    throw;
  } catch (const core::InputError& e) {
    std::fprintf(stderr, "softgrasp-arm: invalid configuration: %s\n", e.what());
    return arm::kExitBadConfig;
  } catch (const ipc::ChannelConflictError& e) {
    std::fprintf(stderr, "softgrasp-arm: setup conflict: %s\n", e.what());
    return arm::kExitSetupConflict;
  } catch (const rt::RealtimeError& e) {
    std::fprintf(stderr, "softgrasp-arm: realtime setup failed: %s\n", e.what());
    return arm::kExitRealtimeFailed;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "softgrasp-arm: %s failed: %s\n", what_failed, e.what());
    return arm::kExitRuntimeError;
  } catch (...) {
    std::fprintf(stderr, "softgrasp-arm: %s failed: unknown exception\n", what_failed);
    return arm::kExitRuntimeError;
  }
}

int run(int argc, char** argv) {
  // First, before any thread exists: every thread inherits the blocked mask.
  rt::ShutdownSignals signals;
  std::string config_path;
  bool check_only = false;
  double duration_s = 0.0;
  std::string log_level = "info";
  CLI::App app{"softgrasp-arm: CANopen (CiA 301/402) driver of one arm and its gripper (docs/arm.md)"};
  app.add_option("--config", config_path, "Arm config YAML (config/arms/*.yaml)")->required();
  app.add_flag(
      "--check-config", check_only,
      "Validate the config (kinematics, limits, node ids, channel names), then exit (0 ok, 2 invalid); "
      "opens no bus and no channel");
  app.add_option("--duration", duration_s, "Stop by itself after S seconds (tests, benchmarks)")
      ->check(CLI::Range(0.001, 1.0e6));
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? arm::kExitOk : arm::kExitUsage;
  }
  spdlog::set_default_logger(spdlog::stderr_color_mt("softgrasp-arm"));
  spdlog::set_level(spdlog::level::from_str(log_level));

  arm::ArmConfig config;
  try {
    config = arm::load_arm_config(config_path);
    (void)kinematics::ArmModel(config.kinematics, config.source_file + ": joints");
  } catch (...) {
    return report_failure("loading the config");
  }
  if (check_only) {
    std::printf("%s: OK (arm '%s', %s bus, cell '%s')\n", config_path.c_str(), config.name.c_str(),
                config.can.backend == arm::CanBackend::kMock ? "mock" : config.can.interface.c_str(),
                config.channels.cell.c_str());
    return arm::kExitOk;
  }
  std::unique_ptr<arm::ArmDriver> driver;
  try {
    driver = std::make_unique<arm::ArmDriver>(config, arm::DriverOptions{.duration_s = duration_s});
  } catch (...) {
    return report_failure("setup");
  }
  try {
    return driver->run(signals);
  } catch (...) {
    return report_failure("the driver");
  }
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (...) {
    return report_failure("softgrasp-arm");
  }
}
