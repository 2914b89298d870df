#include "ipc/segment_name.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "ipc/errors.hpp"

namespace softgrasp::ipc {
namespace {

using ::testing::HasSubstr;

TEST(SegmentName, BuildsSoftgraspCellChannel) {
  EXPECT_EQ(segment_name("cell1", "arm_state"), "/softgrasp.cell1.arm_state");
  EXPECT_EQ(segment_name("lab-2", "gripper_command"), "/softgrasp.lab-2.gripper_command");
}

TEST(SegmentName, RejectsEmptyPartsAndSeparators) {
  EXPECT_THROW((void)segment_name("", "arm_state"), ConfigError);
  EXPECT_THROW((void)segment_name("cell", ""), ConfigError);
  EXPECT_THROW((void)segment_name("cell.1", "arm"), ConfigError);
  EXPECT_THROW((void)segment_name("cell", "arm/state"), ConfigError);
  try {
    (void)segment_name("cell", "arm state");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("channel 'arm state'"));
    EXPECT_THAT(e.what(), HasSubstr("[A-Za-z0-9_-]"));
  }
}

TEST(SegmentName, ValidatesFullNames) {
  EXPECT_NO_THROW(validate_segment_name("/softgrasp.a.b"));
  EXPECT_THROW(validate_segment_name("softgrasp.a.b"), ConfigError);  // no leading slash
  EXPECT_THROW(validate_segment_name("/"), ConfigError);
  EXPECT_THROW(validate_segment_name("/a/b"), ConfigError);
  EXPECT_THROW(validate_segment_name("/" + std::string(300, 'a')), ConfigError);
}

}  // namespace
}  // namespace softgrasp::ipc
