#pragma once
// Typed, validating access to a YAML document, for the loaders of
// softgrasp's YAML files (scenes, cell configs). The only softgrasp header
// that includes yaml-cpp; include it from .cpp files only.
//
// Every failure throws core::InputError in one form:
//   "<file>: <key.path>: <what was expected>, got <what was there> (line N)"
// e.g. "cell.yaml: realtime.policy: expected enforce or best_effort, got 'fast' (line 12)".
// Unknown keys are errors with a "did you mean" hint, and so are duplicate
// keys: a typo must not leave a default silently in force.

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "softgrasp/core/spelling.hpp"

namespace softgrasp::core {

class YamlReader {
 public:
  /// The largest YAML document read (1 MiB). yaml-cpp keeps a node of a few
  /// hundred bytes per scalar, so a document of flow lists ("[1,1,1,...") costs
  /// ~100× its size in memory; a scene or cell config is a few kB (an
  /// explicit list of every node tag of a 10^5-node mesh is ~700 kB).
  static constexpr std::size_t kMaxBytes = std::size_t{1} << 20;

  /// `file` names the document in every message.
  explicit YamlReader(std::string file) : file_(std::move(file)) {}

  [[nodiscard]] const std::string& file() const { return file_; }

  /// Parses YAML text. Invalid YAML: "<file>: (yaml): not valid YAML: <reason> (line N, column M)";
  /// text over kMaxBytes: "<file>: (yaml): N bytes, more than ...".
  [[nodiscard]] YAML::Node parse(std::string_view text) const;

  /// "<file>: <key>: <message> (line N)"; the line is that of `at` when it has one.
  [[noreturn]] void fail(std::string_view key, const YAML::Node& at, std::string_view message) const;
  /// "<file>: <key>: <message>".
  [[noreturn]] void fail(std::string_view key, std::string_view message) const;

  /// The entries of a mapping by key. Not a mapping, a key that is not a
  /// plain name, an unknown key (the message lists `allowed` and suggests
  /// the closest) and a duplicate key are errors. `prefix` is the key path
  /// of the mapping ("" at the top level).
  [[nodiscard]] std::map<std::string, YAML::Node> entries(const YAML::Node& map, const std::string& prefix,
                                                          const std::vector<std::string_view>& allowed) const;

  /// A finite number.
  [[nodiscard]] double number(const YAML::Node& n, const std::string& key) const;
  /// An integer; `what` says which ("an integer in [1, 99]").
  [[nodiscard]] long long integer(const YAML::Node& n, const std::string& key, std::string_view what) const;
  /// A finite number in [lo, hi]; `unit` completes the message ("expected
  /// a number in [0.001, 10] s, got 100"). Every number of a config file
  /// has a plausible range: a value far outside it is a typo or a unit
  /// error, and some (a timeout of 1e300 s) would overflow the nanosecond
  /// clocks.
  [[nodiscard]] double number_in(const YAML::Node& n, const std::string& key, double lo, double hi,
                                 std::string_view unit) const;
  /// An integer in [lo, hi].
  [[nodiscard]] long long integer_in(const YAML::Node& n, const std::string& key, long long lo,
                                     long long hi) const;
  /// true or false.
  [[nodiscard]] bool boolean(const YAML::Node& n, const std::string& key) const;
  /// A non-empty scalar string; `what` says what it names.
  [[nodiscard]] std::string text(const YAML::Node& n, const std::string& key, std::string_view what) const;
  /// A scalar string that may be empty ('' or no value).
  [[nodiscard]] std::string text_or_empty(const YAML::Node& n, const std::string& key,
                                          std::string_view what) const;

  /// One of `names`, parsed by `parse` (std::string_view -> std::optional<E>,
  /// e.g. planner::parse_grasp_method): anything else is "expected a, b or
  /// c, got 'x'" with a "did you mean" hint.
  template <typename Parse>
  [[nodiscard]] auto choice(const YAML::Node& n, const std::string& key,
                            std::span<const std::string_view> names, Parse&& parse) const {
    const std::string given = text(n, key, alternatives(names));
    const auto value = parse(std::string_view(given));
    if (!value) fail(key, n, not_a_choice(given, names));
    return *value;
  }

  /// "nothing", "'text'", "a list of N" or "a mapping": what a node holds, for "got ..." in messages.
  [[nodiscard]] static std::string describe(const YAML::Node& n);

 private:
  std::string file_;
};

}  // namespace softgrasp::core
