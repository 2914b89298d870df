#include "yaml_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "softgrasp/core/error.hpp"

namespace softgrasp::config::detail {
namespace {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1);
  std::vector<std::size_t> cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string join(const std::vector<std::string_view>& items) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += ", ";
    out += items[i];
  }
  return out;
}

}  // namespace

void YamlReader::fail(std::string_view key, const YAML::Node& at, std::string_view message) const {
  std::string where;
  if (at.IsDefined() && at.Mark().line >= 0) where = fmt::format(" (line {})", at.Mark().line + 1);
  throw core::InputError(fmt::format("{}: {}: {}{}", file_, key, message, where));
}

void YamlReader::fail(std::string_view key, std::string_view message) const {
  throw core::InputError(fmt::format("{}: {}: {}", file_, key, message));
}

std::map<std::string, YAML::Node> YamlReader::entries(const YAML::Node& map, const std::string& prefix,
                                                      const std::vector<std::string_view>& allowed) const {
  const std::string here = prefix.empty() ? "(top level)" : prefix;
  if (!map.IsMap()) {
    fail(here, map, fmt::format("expected a mapping with keys {}, got {}", join(allowed), describe(map)));
  }
  std::map<std::string, YAML::Node> out;
  for (auto it = map.begin(); it != map.end(); ++it) {
    if (!it->first.IsScalar()) fail(here, it->first, "keys must be plain names");
    const std::string key = it->first.Scalar();
    const std::string path = prefix.empty() ? key : prefix + "." + key;
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string hint;
      std::size_t best = 3;
      for (std::string_view a : allowed) {
        // Close in spelling, or a truncation ("domain" for "domain_id").
        const bool prefix_of = a.starts_with(key) || std::string_view(key).starts_with(a);
        const std::size_t d = prefix_of ? 1 : edit_distance(key, a);
        if (d < best) {
          best = d;
          hint = fmt::format("; did you mean '{}'?", a);
        }
      }
      fail(path, it->first, fmt::format("unknown key (expected one of: {}){}", join(allowed), hint));
    }
    if (!out.emplace(key, it->second).second) fail(path, it->first, "duplicate key");
  }
  return out;
}

std::string YamlReader::describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsScalar()) return fmt::format("'{}'", n.Scalar());
  if (n.IsSequence()) return fmt::format("a list of {}", n.size());
  return "a mapping";
}

double YamlReader::number(const YAML::Node& n, const std::string& key) const {
  double v = 0.0;
  bool ok = n.IsScalar();
  if (ok) {
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      ok = false;
    }
  }
  if (!ok || !std::isfinite(v)) fail(key, n, fmt::format("expected a finite number, got {}", describe(n)));
  return v;
}

long long YamlReader::integer(const YAML::Node& n, const std::string& key, std::string_view what) const {
  long long v = 0;
  bool ok = n.IsScalar();
  if (ok) {
    try {
      v = n.as<long long>();
    } catch (const YAML::Exception&) {
      ok = false;
    }
  }
  if (!ok) fail(key, n, fmt::format("expected {}, got {}", what, describe(n)));
  return v;
}

bool YamlReader::boolean(const YAML::Node& n, const std::string& key) const {
  bool v = false;
  bool ok = n.IsScalar();
  if (ok) {
    try {
      v = n.as<bool>();
    } catch (const YAML::Exception&) {
      ok = false;
    }
  }
  if (!ok) fail(key, n, fmt::format("expected true or false, got {}", describe(n)));
  return v;
}

std::string YamlReader::text(const YAML::Node& n, const std::string& key, std::string_view what) const {
  if (!n.IsScalar() || n.Scalar().empty())
    fail(key, n, fmt::format("expected {}, got {}", what, describe(n)));
  return n.Scalar();
}

std::string YamlReader::text_or_empty(const YAML::Node& n, const std::string& key,
                                      std::string_view what) const {
  if (n.IsNull()) return {};
  if (!n.IsScalar()) fail(key, n, fmt::format("expected {}, got {}", what, describe(n)));
  return n.Scalar();
}

}  // namespace softgrasp::config::detail
