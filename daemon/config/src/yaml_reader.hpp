#pragma once
// Typed, validating access to a YAML mapping for the cell config loader.
// Every failure throws core::InputError "<file>: <key.path>: <what was expected>, got <what> (line N)",
// the same form as libfem's scene errors.

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "softgrasp/core/error.hpp"

namespace softgrasp::config::detail {

class YamlReader {
 public:
  explicit YamlReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(std::string_view key, const YAML::Node& at, std::string_view message) const;
  [[noreturn]] void fail(std::string_view key, std::string_view message) const;

  /// The entries of a mapping by key; unknown keys (with a "did you mean"
  /// hint) and duplicate keys are errors. `prefix`: key path of the mapping.
  [[nodiscard]] std::map<std::string, YAML::Node> entries(const YAML::Node& map, const std::string& prefix,
                                                          const std::vector<std::string_view>& allowed) const;

  [[nodiscard]] double number(const YAML::Node& n, const std::string& key) const;
  [[nodiscard]] long long integer(const YAML::Node& n, const std::string& key, std::string_view what) const;
  [[nodiscard]] bool boolean(const YAML::Node& n, const std::string& key) const;
  /// A non-empty scalar string.
  [[nodiscard]] std::string text(const YAML::Node& n, const std::string& key, std::string_view what) const;
  /// A scalar string that may be empty ('' or an empty value).
  [[nodiscard]] std::string text_or_empty(const YAML::Node& n, const std::string& key,
                                          std::string_view what) const;

  [[nodiscard]] static std::string describe(const YAML::Node& n);

 private:
  std::string file_;
};

}  // namespace softgrasp::config::detail
