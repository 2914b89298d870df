#include "softgrasp/dds/sample_text.hpp"

#include <gtest/gtest.h>

#include <string>

namespace softgrasp::dds {
namespace {

TEST(SampleText, SetTextCutsAndTerminates) {
  messages::BoundedText t;
  set_text(t, std::string(500, 'a'));
  EXPECT_EQ(text_of(t).size(), messages::kMaxTextLength - 1);
  set_text(t, "short");
  EXPECT_EQ(text_of(t), "short");  // the longer text before is cleared
}

TEST(SampleText, TextWithoutNulIsBoundedByTheArray) {
  messages::BoundedText t;
  t.chars.fill('z');
  EXPECT_EQ(text_of(t).size(), messages::kMaxTextLength);
}

TEST(SampleText, EnumNames) {
  EXPECT_EQ(mode_name(messages::Mode::kManipulating), "manipulating");
  EXPECT_EQ(mode_name(static_cast<messages::Mode>(42)), "?");
  EXPECT_EQ(health_name(messages::HealthState::kStale), "STALE");
  EXPECT_EQ(command_name(messages::CommandKind::kReset), "reset");
  EXPECT_EQ(command_name(static_cast<messages::CommandKind>(9)), "?");
}

TEST(SampleText, RequestIdsDiffer) {
  const std::uint64_t a = new_request_id();
  const std::uint64_t b = new_request_id();
  EXPECT_NE(a, b);
}

}  // namespace
}  // namespace softgrasp::dds
