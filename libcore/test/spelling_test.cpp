// "Did you mean" hints and lists of choices.

#include "softgrasp/core/spelling.hpp"

#include <gtest/gtest.h>

#include <array>
#include <string_view>

namespace softgrasp::core {
namespace {

constexpr std::array<std::string_view, 4> kKeys{"policy", "priority", "cpu", "domain_id"};

TEST(Spelling, EditDistanceCountsInsertionsDeletionsAndSubstitutions) {
  EXPECT_EQ(edit_distance("", ""), 0u);
  EXPECT_EQ(edit_distance("fixd", "fixed"), 1u);
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(edit_distance("abc", ""), 3u);
}

TEST(Spelling, ClosestWordIsAtMostTwoEditsOrATruncation) {
  EXPECT_EQ(closest_word("polcy", kKeys), "policy");
  EXPECT_EQ(closest_word("domain", kKeys), "domain_id");  // truncated
  EXPECT_EQ(closest_word("cpus", kKeys), "cpu");
  EXPECT_FALSE(closest_word("affinity", kKeys).has_value());
  EXPECT_FALSE(closest_word("", kKeys).has_value());
}

TEST(Spelling, DidYouMeanIsEmptyWithoutACloseWord) {
  EXPECT_EQ(did_you_mean("prority", kKeys), "; did you mean 'priority'?");
  EXPECT_EQ(did_you_mean("affinity", kKeys), "");
}

TEST(Spelling, ListsAndChoices) {
  constexpr std::array<std::string_view, 3> kChoices{"auto", "exact", "sparse"};
  EXPECT_EQ(join_words(kChoices), "auto, exact, sparse");
  EXPECT_EQ(alternatives(kChoices), "auto, exact or sparse");
  EXPECT_EQ(alternatives(std::span(kChoices).first(1)), "auto");
  EXPECT_EQ(not_a_choice("best", kChoices), "expected auto, exact or sparse, got 'best'");
  EXPECT_EQ(not_a_choice("sparce", kChoices),
            "expected auto, exact or sparse, got 'sparce'; did you mean 'sparse'?");
  EXPECT_EQ(not_a_choice("aut\x01", kChoices),
            "expected auto, exact or sparse, got 'aut\\x01'; did you mean 'auto'?");
}

}  // namespace
}  // namespace softgrasp::core
