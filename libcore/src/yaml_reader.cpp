#include "softgrasp/core/yaml_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "softgrasp/core/error.hpp"
#include "softgrasp/core/text.hpp"

namespace softgrasp::core {
namespace {

/// n.as<T>() for a scalar, false if it is not one or does not convert.
template <typename T>
bool scalar_as(const YAML::Node& n, T& out) {
  if (!n.IsDefined() || !n.IsScalar()) return false;
  try {
    out = n.as<T>();
  } catch (const YAML::Exception&) {
    return false;
  }
  return true;
}

}  // namespace

YAML::Node YamlReader::parse(std::string_view text) const {
  if (text.size() > kMaxBytes) {
    fail("(yaml)", fmt::format("the document is {}, more than the {} a YAML file may have",
                               bytes_text(text.size()), bytes_text(kMaxBytes)));
  }
  try {
    return YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    // yaml-cpp's messages may quote a byte of the input ("unknown escape character: ...").
    fail("(yaml)", fmt::format("not valid YAML: {} (line {}, column {})", escaped(e.msg), e.mark.line + 1,
                               e.mark.column + 1));
  }
}

void YamlReader::fail(std::string_view key, const YAML::Node& at, std::string_view message) const {
  std::string where;
  if (at.IsDefined() && at.Mark().line >= 0) where = fmt::format(" (line {})", at.Mark().line + 1);
  throw InputError(fmt::format("{}: {}: {}{}", file_, key, message, where));
}

void YamlReader::fail(std::string_view key, std::string_view message) const {
  throw InputError(fmt::format("{}: {}: {}", file_, key, message));
}

std::map<std::string, YAML::Node> YamlReader::entries(const YAML::Node& map, const std::string& prefix,
                                                      const std::vector<std::string_view>& allowed) const {
  const std::string here = prefix.empty() ? "(top level)" : prefix;
  if (!map.IsDefined() || !map.IsMap()) {
    fail(here, map,
         fmt::format("expected a mapping with keys {}, got {}", join_words(allowed), describe(map)));
  }
  std::map<std::string, YAML::Node> out;
  for (auto it = map.begin(); it != map.end(); ++it) {
    if (!it->first.IsScalar()) fail(here, it->first, "keys must be plain names");
    const std::string& raw = it->first.Scalar();
    // A key from the file is named as it is when printable, else quoted with raw bytes escaped.
    const std::string key = name_text(raw);
    const std::string path = prefix.empty() ? key : prefix + "." + key;
    if (std::find(allowed.begin(), allowed.end(), raw) == allowed.end()) {
      fail(path, it->first,
           fmt::format("unknown key (expected one of: {}){}", join_words(allowed),
                       did_you_mean(raw, allowed)));
    }
    if (!out.emplace(raw, it->second).second) fail(path, it->first, "duplicate key");
  }
  return out;
}

std::string YamlReader::describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsScalar()) return quote_token(n.Scalar());
  if (n.IsSequence()) return fmt::format("a list of {}", n.size());
  return "a mapping";
}

double YamlReader::number(const YAML::Node& n, const std::string& key) const {
  double v = 0.0;
  if (!scalar_as(n, v) || !std::isfinite(v)) {
    fail(key, n, fmt::format("expected a finite number, got {}", describe(n)));
  }
  return v;
}

long long YamlReader::integer(const YAML::Node& n, const std::string& key, std::string_view what) const {
  long long v = 0;
  if (!scalar_as(n, v)) fail(key, n, fmt::format("expected {}, got {}", what, describe(n)));
  return v;
}

double YamlReader::number_in(const YAML::Node& n, const std::string& key, double lo, double hi,
                             std::string_view unit) const {
  const double v = number(n, key);
  if (!(v >= lo && v <= hi)) {
    fail(key, n, fmt::format("expected a number in [{:g}, {:g}] {}, got {:g}", lo, hi, unit, v));
  }
  return v;
}

long long YamlReader::integer_in(const YAML::Node& n, const std::string& key, long long lo,
                                 long long hi) const {
  const std::string what = fmt::format("an integer in [{}, {}]", lo, hi);
  const long long v = integer(n, key, what);
  if (v < lo || v > hi) fail(key, n, fmt::format("expected {}, got {}", what, v));
  return v;
}

bool YamlReader::boolean(const YAML::Node& n, const std::string& key) const {
  bool v = false;
  if (!scalar_as(n, v)) fail(key, n, fmt::format("expected true or false, got {}", describe(n)));
  return v;
}

std::string YamlReader::text(const YAML::Node& n, const std::string& key, std::string_view what) const {
  if (!n.IsDefined() || !n.IsScalar() || n.Scalar().empty()) {
    fail(key, n, fmt::format("expected {}, got {}", what, describe(n)));
  }
  return n.Scalar();
}

std::string YamlReader::text_or_empty(const YAML::Node& n, const std::string& key,
                                      std::string_view what) const {
  if (!n.IsDefined() || n.IsNull()) return {};
  if (!n.IsScalar()) fail(key, n, fmt::format("expected {}, got {}", what, describe(n)));
  return n.Scalar();
}

}  // namespace softgrasp::core
