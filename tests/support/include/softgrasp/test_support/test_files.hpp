#pragma once
// Files for tests: the shipped data of the source tree, and scratch
// directories that clean up after themselves. Header-only; every test
// executable gets SOFTGRASP_SOURCE_DIR from softgrasp_add_tests.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

#ifndef SOFTGRASP_SOURCE_DIR
#error "SOFTGRASP_SOURCE_DIR must be defined (softgrasp_add_tests does)"
#endif

namespace softgrasp::test_support {

/// A file of the source tree, e.g. shipped_file("config/cells/mock_liver.yaml").
inline std::filesystem::path shipped_file(std::string_view relative) {
  return std::filesystem::path(SOFTGRASP_SOURCE_DIR) / std::string(relative);
}

/// A shipped scene file: config/scenes/NAME.
inline std::filesystem::path scene_file(std::string_view name) {
  return shipped_file("config/scenes") / std::string(name);
}

/// A fresh directory under $TMPDIR, removed with everything in it at scope exit.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "softgrasp-test-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) std::abort();
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  /// Writes `content` (bytes as given) to path()/name, creating parent
  /// directories, and returns the full path.
  std::filesystem::path write(std::string_view name, std::string_view content) const {
    const std::filesystem::path p = path_ / std::string(name);
    std::filesystem::create_directories(p.parent_path());
    std::ofstream out(p, std::ios::binary);
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    return p;
  }

 private:
  std::filesystem::path path_;
};

/// `f()`, run on another thread; if it has not returned within `limit`, the
/// test fails and the process ends (a read that blocks for ever, on a FIFO
/// say, must fail the test instead of hanging the suite).
template <typename F>
auto finishes_within(std::chrono::seconds limit, F&& f) {
  auto result = std::async(std::launch::async, std::forward<F>(f));
  if (result.wait_for(limit) != std::future_status::ready) {
    ADD_FAILURE() << "did not finish within " << limit.count() << " s";
    std::fprintf(stderr, "a call did not finish within %lld s: ending the test process\n",
                 static_cast<long long>(limit.count()));
    std::fflush(stderr);
    std::_Exit(1);
  }
  return result.get();
}

/// A process-wide scratch directory at a fixed path, removed at exit if
/// every test passed (kept for inspection after a failure, or always with
/// SOFTGRASP_KEEP_TEST_FILES=1).
class ScratchRoot {
 public:
  explicit ScratchRoot(std::filesystem::path path) : path_(std::move(path)) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchRoot() {
    const char* keep = std::getenv("SOFTGRASP_KEEP_TEST_FILES");
    const ::testing::UnitTest* unit = ::testing::UnitTest::GetInstance();
    if ((keep == nullptr || *keep == '\0' || *keep == '0') && unit != nullptr && !unit->Failed()) {
      std::error_code ignored;
      std::filesystem::remove_all(path_, ignored);
    }
  }
  ScratchRoot(const ScratchRoot&) = delete;
  ScratchRoot& operator=(const ScratchRoot&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace softgrasp::test_support
