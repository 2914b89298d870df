#pragma once
// Helpers for messages about a word that is not one of a fixed set (a YAML
// key, a command-line choice, a cell setting): the closest allowed word as a
// "did you mean" hint, and the allowed words as a readable list.

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace softgrasp::core {

/// Levenshtein distance (insertions, deletions, substitutions; bytes).
[[nodiscard]] std::size_t edit_distance(std::string_view a, std::string_view b);

/// The word of `allowed` closest to `word`: at most two edits away, or a
/// truncation of it or by it ("domain" for "domain_id"). The first of equally
/// close words; nullopt if none is close.
[[nodiscard]] std::optional<std::string_view> closest_word(std::string_view word,
                                                           std::span<const std::string_view> allowed);

/// "; did you mean 'x'?" with the closest_word, or "" when none is close.
[[nodiscard]] std::string did_you_mean(std::string_view word, std::span<const std::string_view> allowed);

/// "a, b, c": the words joined with ", ".
[[nodiscard]] std::string join_words(std::span<const std::string_view> words);

/// "a, b or c": the words as a list of alternatives.
[[nodiscard]] std::string alternatives(std::span<const std::string_view> words);

/// "expected a, b or c, got 'x'" plus the did_you_mean hint: the message for
/// a value that is not one of the choices.
[[nodiscard]] std::string not_a_choice(std::string_view got, std::span<const std::string_view> choices);

}  // namespace softgrasp::core
