// The YAML reader of the loaders: the message form, unknown and duplicate
// keys with their hint, typed scalars and choices.

#include "softgrasp/core/yaml_reader.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <optional>
#include <string>

#include "softgrasp/core/error.hpp"
#include "softgrasp/core/text.hpp"

namespace softgrasp::core {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

enum class Policy { kEnforce, kBestEffort };

std::optional<Policy> parse_policy(std::string_view s) {
  if (s == "enforce") return Policy::kEnforce;
  if (s == "best_effort") return Policy::kBestEffort;
  return std::nullopt;
}

constexpr std::array<std::string_view, 2> kPolicies{"enforce", "best_effort"};

TEST(YamlReader, RawBytesOfTheDocumentAreEscapedInMessages) {
  const YamlReader r("cell.yaml");
  const std::string key = "\x1b[2Jpol\x7f";
  EXPECT_THAT([&] { (void)r.entries(r.parse(key + ": 1\n"), "", {"policy"}); },
              ThrowsMessage<InputError>(HasSubstr("cell.yaml: '\\x1b[2Jpol\\x7f': unknown key")));
  try {
    (void)r.parse("a: \"\\\x01\"\n");  // an unknown escape of a raw control byte
    FAIL() << "parsed";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("not valid YAML"));
    EXPECT_TRUE(is_printable(e.what())) << e.what();
  }
}

TEST(YamlReader, RefusesADocumentOverItsLimit) {
  const YamlReader r("scene.yaml");
  const std::string big = "a: [" + std::string(YamlReader::kMaxBytes, '1') + "]\n";
  EXPECT_THAT([&] { (void)r.parse(big); },
              ThrowsMessage<InputError>(HasSubstr("scene.yaml: (yaml): the document is 1048582 bytes")));
}

TEST(YamlReader, EntriesRejectUnknownAndDuplicateKeys) {
  const YamlReader r("cell.yaml");
  const YAML::Node root = r.parse("realtime:\n  polcy: enforce\n");
  const auto top = r.entries(root, "", {"realtime", "dds"});
  ASSERT_TRUE(top.contains("realtime"));
  EXPECT_THAT(
      [&] {
        (void)r.entries(top.at("realtime"), "realtime", {"policy", "priority"});
      },
      ThrowsMessage<InputError>(
          "cell.yaml: realtime.polcy: unknown key (expected one of: policy, priority); did you mean "
          "'policy'? (line 2)"));
  EXPECT_THAT([&] { (void)r.entries(r.parse("a: 1\na: 2\n"), "", {"a"}); },
              ThrowsMessage<InputError>("cell.yaml: a: duplicate key (line 2)"));
  EXPECT_THAT(
      [&] {
        (void)r.entries(r.parse("- a\n"), "", {"a", "b"});
      },
      ThrowsMessage<InputError>(
          "cell.yaml: (top level): expected a mapping with keys a, b, got a list of 1 (line 1)"));
}

TEST(YamlReader, InvalidYamlNamesLineAndColumn) {
  const YamlReader r("bad.yaml");
  EXPECT_THAT([&] { (void)r.parse("a: [1\nb: {\n"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("bad.yaml: (yaml): not valid YAML: "),
                                              HasSubstr("(line "), HasSubstr(", column "))));
}

TEST(YamlReader, TypedScalars) {
  const YamlReader r("s.yaml");
  const YAML::Node n = r.parse("{x: 1.5, n: 3, b: true, s: abc, e: '', bad: [1, 2], inf: .inf}");
  EXPECT_EQ(r.number(n["x"], "x"), 1.5);
  EXPECT_EQ(r.integer(n["n"], "n", "an integer"), 3);
  EXPECT_TRUE(r.boolean(n["b"], "b"));
  EXPECT_EQ(r.text(n["s"], "s", "a name"), "abc");
  EXPECT_EQ(r.text_or_empty(n["e"], "e", "text"), "");
  EXPECT_THAT([&] { (void)r.number(n["s"], "s"); },
              ThrowsMessage<InputError>("s.yaml: s: expected a finite number, got 'abc' (line 1)"));
  EXPECT_THAT([&] { (void)r.number(n["inf"], "inf"); },
              ThrowsMessage<InputError>(HasSubstr("inf: expected a finite number, got '.inf'")));
  EXPECT_THAT([&] { (void)r.integer(n["x"], "x", "an integer node tag"); },
              ThrowsMessage<InputError>("s.yaml: x: expected an integer node tag, got '1.5' (line 1)"));
  EXPECT_THAT([&] { (void)r.boolean(n["s"], "s"); },
              ThrowsMessage<InputError>(HasSubstr("s: expected true or false, got 'abc'")));
  EXPECT_THAT([&] { (void)r.text(n["e"], "e", "a name"); },
              ThrowsMessage<InputError>(HasSubstr("e: expected a name, got ''")));
  EXPECT_THAT([&] { (void)r.text(n["bad"], "bad", "a name"); },
              ThrowsMessage<InputError>(HasSubstr("bad: expected a name, got a list of 2")));
  EXPECT_THAT([&] { (void)r.text(n["missing"], "missing", "a name"); },
              ThrowsMessage<InputError>("s.yaml: missing: expected a name, got nothing"));
}

TEST(YamlReader, ChoicesListTheNamesAndSuggest) {
  const YamlReader r("cell.yaml");
  const YAML::Node n = r.parse("{a: enforce, b: best_efort, c: fast}");
  EXPECT_EQ(r.choice(n["a"], "realtime.policy", kPolicies, parse_policy), Policy::kEnforce);
  EXPECT_THAT([&] { (void)r.choice(n["b"], "realtime.policy", kPolicies, parse_policy); },
              ThrowsMessage<InputError>("cell.yaml: realtime.policy: expected enforce or best_effort, got "
                                        "'best_efort'; did you mean 'best_effort'? (line 1)"));
  EXPECT_THAT([&] { (void)r.choice(n["c"], "realtime.policy", kPolicies, parse_policy); },
              ThrowsMessage<InputError>(
                  "cell.yaml: realtime.policy: expected enforce or best_effort, got 'fast' (line 1)"));
}

}  // namespace
}  // namespace softgrasp::core
