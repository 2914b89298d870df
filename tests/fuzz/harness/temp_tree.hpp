#pragma once
// A scratch directory for the harnesses whose parser reads other files
// (a scene's mesh, a cell's scene and DDS file): made once per process,
// removed at exit.

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>

namespace softgrasp::fuzz {

inline const std::filesystem::path& temp_tree() {
  static const std::filesystem::path root = [] {
    std::string pattern = (std::filesystem::temp_directory_path() / "softgrasp-fuzz-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) std::abort();
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(temp_tree(), ignored);
    });
    return std::filesystem::path(pattern);
  }();
  return root;
}

/// Writes `text` to temp_tree()/relative (creating directories).
inline void write_temp(std::string_view relative, std::string_view text) {
  const std::filesystem::path p = temp_tree() / std::string(relative);
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

/// temp_tree()/relative as a symbolic link to a file of the source tree.
inline void link_shipped(std::string_view relative, std::string_view shipped) {
  const std::filesystem::path p = temp_tree() / std::string(relative);
  std::filesystem::create_directories(p.parent_path());
  std::error_code ignored;
  std::filesystem::create_symlink(std::filesystem::path(SOFTGRASP_SOURCE_DIR) / std::string(shipped), p,
                                  ignored);
}

}  // namespace softgrasp::fuzz
