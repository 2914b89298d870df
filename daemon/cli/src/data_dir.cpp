#include "data_dir.hpp"

#include <cstdlib>
#include <string>
#include <string_view>
#include <system_error>

#include "softgrasp/core/error.hpp"

#ifndef SOFTGRASP_DATA_FROM_BINDIR
#error "SOFTGRASP_DATA_FROM_BINDIR must be defined (softgrasp_mirror_data_dir does)"
#endif

namespace softgrasp::cli {

std::filesystem::path data_dir() {
  if (const char* env = std::getenv("SOFTGRASP_DATA_DIR"); env != nullptr && *env != '\0') {
    return std::filesystem::path(env).lexically_normal();
  }
  std::error_code ec;
  std::string exe = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  if (ec) {
    throw core::SystemError("readlink /proc/self/exe failed: " + core::errno_text(ec.value()), ec.value());
  }
  // The kernel marks an executable replaced while running (a package
  // upgrade); its directory is still the right one.
  constexpr std::string_view kDeleted = " (deleted)";
  if (exe.ends_with(kDeleted)) exe.resize(exe.size() - kDeleted.size());
  return (std::filesystem::path(exe).parent_path() / SOFTGRASP_DATA_FROM_BINDIR).lexically_normal();
}

std::filesystem::path default_plot_script() { return data_dir() / "plot_planner_bench.py"; }

}  // namespace softgrasp::cli
