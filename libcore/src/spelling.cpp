#include "softgrasp/core/spelling.hpp"

#include <algorithm>
#include <vector>

#include "softgrasp/core/text.hpp"

namespace softgrasp::core {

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

std::optional<std::string_view> closest_word(std::string_view word,
                                             std::span<const std::string_view> allowed) {
  if (word.empty()) return std::nullopt;
  std::optional<std::string_view> best_word;
  std::size_t best = 3;  // two edits at most
  for (const std::string_view a : allowed) {
    // A truncation counts as one edit, however long the missing part is.
    const bool truncation = a.starts_with(word) || word.starts_with(a);
    const std::size_t d = truncation ? 1 : edit_distance(word, a);
    if (d < best) {
      best = d;
      best_word = a;
    }
  }
  return best_word;
}

std::string did_you_mean(std::string_view word, std::span<const std::string_view> allowed) {
  const auto best = closest_word(word, allowed);
  return best ? "; did you mean '" + std::string(*best) + "'?" : std::string();
}

std::string join_words(std::span<const std::string_view> words) {
  std::string out;
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (i > 0) out += ", ";
    out += words[i];
  }
  return out;
}

std::string alternatives(std::span<const std::string_view> words) {
  std::string out;
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (i > 0) out += i + 1 == words.size() ? " or " : ", ";
    out += words[i];
  }
  return out;
}

std::string not_a_choice(std::string_view got, std::span<const std::string_view> choices) {
  return "expected " + alternatives(choices) + ", got " + quote_token(got) + did_you_mean(got, choices);
}

}  // namespace softgrasp::core
