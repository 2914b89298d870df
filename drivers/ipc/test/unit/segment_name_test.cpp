#include "softgrasp/ipc/segment_name.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "softgrasp/core/error.hpp"
#include "softgrasp/ipc/errors.hpp"

namespace softgrasp::ipc {
namespace {

using ::testing::HasSubstr;

TEST(SegmentName, BuildsSoftgraspCellChannel) {
  EXPECT_EQ(segment_name("cell1", "arm_state"), "/softgrasp.cell1.arm_state");
  EXPECT_EQ(segment_name("lab-2", "gripper_command"), "/softgrasp.lab-2.gripper_command");
}

TEST(SegmentName, RejectsEmptyPartsAndSeparators) {
  EXPECT_THROW((void)segment_name("", "arm_state"), core::InputError);
  EXPECT_THROW((void)segment_name("cell", ""), core::InputError);
  EXPECT_THROW((void)segment_name("cell.1", "arm"), core::InputError);
  EXPECT_THROW((void)segment_name("cell", "arm/state"), core::InputError);
  try {
    (void)segment_name("cell", "arm state");
    FAIL() << "expected core::InputError";
  } catch (const core::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("channel 'arm state'"));
    EXPECT_THAT(e.what(), HasSubstr("[A-Za-z0-9_-]"));
  }
}

TEST(SegmentName, ValidatesFullNames) {
  EXPECT_NO_THROW(validate_segment_name("/softgrasp.a.b"));
  EXPECT_THROW(validate_segment_name("softgrasp.a.b"), core::InputError);  // no leading slash
  EXPECT_THROW(validate_segment_name("/"), core::InputError);
  EXPECT_THROW(validate_segment_name("/a/b"), core::InputError);
  EXPECT_THROW(validate_segment_name("/" + std::string(300, 'a')), core::InputError);
}

}  // namespace
}  // namespace softgrasp::ipc
