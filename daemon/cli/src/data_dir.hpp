#pragma once
// Where `softgrasp` finds the data it ships (the bench plot script; the
// scenes and targets are beside it): relative to its own executable, so an
// installed tree works under any prefix and no build or source path is
// compiled in. The build tree mirrors the installed layout next to the
// built binary (softgrasp_mirror_data_dir in cmake/SoftgraspInstall.cmake).

#include <filesystem>

namespace softgrasp::cli {

/// The shipped-data directory: $SOFTGRASP_DATA_DIR when set and not empty,
/// else <directory of /proc/self/exe>/SOFTGRASP_DATA_FROM_BINDIR
/// (../share/softgrasp for the usual layout), normalised. Whether it exists
/// is the caller's to check. Throws core::SystemError if the executable's
/// path cannot be read.
[[nodiscard]] std::filesystem::path data_dir();

/// data_dir() / "plot_planner_bench.py": what `bench planner` runs for its
/// plots unless --plot-script names another.
[[nodiscard]] std::filesystem::path default_plot_script();

}  // namespace softgrasp::cli
