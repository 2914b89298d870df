#include "softgrasp/ipc/shm_segment.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <utility>

#include "ipc_test_support.hpp"

namespace softgrasp::ipc {
namespace {

using testing::ScopedSegmentName;

TEST(ShmSegment, OpenOfMissingNameIsEnoent) {
  ScopedSegmentName name("missing");
  auto s = ShmSegment::open(name.str().c_str(), ShmSegment::Access::kReadOnly);
  ASSERT_FALSE(s.has_value());
  EXPECT_EQ(s.error().error_number, ENOENT);
  EXPECT_STREQ(s.error().call, "shm_open(O_RDONLY)");
}

TEST(ShmSegment, CreateResizeMapAndReopenSeesTheSameBytes) {
  ScopedSegmentName name("roundtrip");
  auto w = ShmSegment::create_exclusive(name.str().c_str(), 0600);
  ASSERT_TRUE(w.has_value());
  ASSERT_TRUE(w->resize(4096));
  ASSERT_TRUE(w->map(4096));
  std::memcpy(w->data(), "hello", 6);

  auto r = ShmSegment::open(name.str().c_str(), ShmSegment::Access::kReadOnly);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->file_size(), 4096u);
  EXPECT_EQ(r->id(), w->id());
  ASSERT_TRUE(r->map(4096));
  EXPECT_STREQ(reinterpret_cast<const char*>(r->data()), "hello");
  // Mapping past the end would SIGBUS on access: refused up front.
  EXPECT_FALSE(r->map(8192).has_value());
}

TEST(ShmSegment, CreateExclusiveRefusesAnExistingName) {
  ScopedSegmentName name("excl");
  auto a = ShmSegment::create_exclusive(name.str().c_str(), 0600);
  ASSERT_TRUE(a.has_value());
  auto b = ShmSegment::create_exclusive(name.str().c_str(), 0600);
  ASSERT_FALSE(b.has_value());
  EXPECT_EQ(b.error().error_number, EEXIST);
}

TEST(ShmSegment, MoveTransfersOwnershipAndKeepsTheMapping) {
  ScopedSegmentName name("move");
  auto a = ShmSegment::create_exclusive(name.str().c_str(), 0600);
  ASSERT_TRUE(a && a->resize(64) && a->map(64));
  std::byte* data = a->data();
  ShmSegment b = std::move(*a);
  EXPECT_FALSE(a->is_open());
  EXPECT_FALSE(a->is_mapped());
  EXPECT_TRUE(b.is_open());
  EXPECT_EQ(b.data(), data);
  ShmSegment c;
  c = std::move(b);
  EXPECT_EQ(c.data(), data);
  EXPECT_FALSE(b.is_mapped());
}

TEST(ShmSegment, ByteLockIsExclusiveAcrossOpenDescriptionsAndDropsOnClose) {
  ScopedSegmentName name("lock");
  auto a = ShmSegment::create_exclusive(name.str().c_str(), 0600);
  ASSERT_TRUE(a.has_value());
  auto b = ShmSegment::open(name.str().c_str(), ShmSegment::Access::kReadWrite);
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(a->try_lock_byte(0), true);
  EXPECT_EQ(b->try_lock_byte(0), false);  // same process, other description: still excluded
  EXPECT_EQ(b->try_lock_byte(1), true);   // another byte is another role
  a->reset();
  EXPECT_EQ(b->try_lock_byte(0), true);
}

}  // namespace
}  // namespace softgrasp::ipc
