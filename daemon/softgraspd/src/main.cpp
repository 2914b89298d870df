// softgraspd: the fixed-rate control daemon of one robot cell.
//   softgraspd --config cell.yaml [--check-config] [--duration S] [--log-level L]
// The only translation unit that includes CLI11. docs/daemon.md.

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "daemon.hpp"
#include "exit_codes.hpp"
#include "libfem/errors.hpp"
#include "rt/config_error.hpp"
#include "rt/shutdown_signals.hpp"

int main(int argc, char** argv) {
  using namespace softgrasp;
  // First, before any thread exists: every thread inherits the blocked mask.
  rt::ShutdownSignals signals;

  daemon::DaemonOptions options;
  bool check_only = false;
  std::string log_level = "info";
  double duration_s = 0.0;
  CLI::App app{"softgraspd: fixed-rate soft-tissue manipulation control daemon (docs/daemon.md)"};
  app.add_option("--config", options.config_path, "Cell config YAML (config/cells/*.yaml)")->required();
  app.add_flag("--check-config", check_only, "Validate the cell config and its scene, then exit (0 ok, 2 invalid)");
  app.add_option("--duration", duration_s, "Stop by itself after S seconds (tests, benchmarks)")
      ->check(CLI::PositiveNumber);
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? daemon::kExitOk : daemon::kExitUsage;
  }
  if (duration_s > 0.0) options.duration_s = duration_s;

  // Logs on stderr (the journal under systemd); stdout stays for --check-config's verdict.
  spdlog::set_default_logger(spdlog::stderr_color_mt("softgraspd"));
  spdlog::set_level(spdlog::level::from_str(log_level));

  daemon::Daemon d(options);
  try {
    d.setup();
  } catch (const rt::ConfigError& e) {
    fmt::print(stderr, "softgraspd: invalid cell config: {}\n", e.what());
    return daemon::kExitBadConfig;
  } catch (const fem::InputError& e) {
    fmt::print(stderr, "softgraspd: invalid scene: {}\n", e.what());
    return daemon::kExitBadConfig;
  }
  if (check_only) {
    fmt::print("{}: OK (cell '{}', scene '{}')\n", options.config_path, d.config().name, d.scene().name);
    return daemon::kExitOk;
  }

  // Wiring point (lead): construct the control cycle and the DDS bridge from
  // d.config() / d.scene() here, then d.set_tick_handler(...) and d.hooks().
  try {
    return d.run(signals);
  } catch (const std::exception& e) {
    spdlog::critical("softgraspd: {}", e.what());
    return daemon::kExitRuntimeError;
  }
}
