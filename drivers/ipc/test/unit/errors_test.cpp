// Setup errors throw typed exceptions that name the channel, the call and
// the errno text.
#include "softgrasp/ipc/errors.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <string>

#include "ipc_test_support.hpp"
#include "softgrasp/ipc/latest_value_channel.hpp"
#include "softgrasp/ipc/ring_channel.hpp"
#include "stress_payload.hpp"

namespace softgrasp::ipc {
namespace {

using ::testing::HasSubstr;
using testing::ScopedSegmentName;
using testing::StressMessage;
using testing::StressPayload;

TEST(SystemErrorMessage, NamesChannelCallAndErrno) {
  const SystemError e("/softgrasp.c.x", "shm_open(O_RDONLY)", EACCES);
  EXPECT_STREQ(e.what(),
               "ipc channel '/softgrasp.c.x': shm_open(O_RDONLY) failed: Permission denied (errno 13)");
  EXPECT_EQ(e.error_number(), EACCES);
  EXPECT_EQ(e.channel(), "/softgrasp.c.x");
}

// Runs `body` in a child that cannot open a mode-0000 segment: as root it
// drops to nobody (root bypasses permission bits); otherwise mode 0000
// already excludes the owner.
template <class Body>
void in_unprivileged_child(Body body) {
  if (geteuid() == 0) {
    if (setgid(65534) != 0 || setuid(65534) != 0) std::_Exit(10);
  }
  std::_Exit(body());
}

// The default ("fast") death-test style forks at the statement, so the
// segment is created (and removed) by the parent; no threads run here.
class PermissionDenied : public ::testing::Test {};

TEST_F(PermissionDenied, ReaderSetupThrowsSystemErrorWithTheErrnoText) {
  ScopedSegmentName name("eacces");
  WriterOptions o(name);
  o.mode = 0;
  LatestValueWriter<StressPayload> writer(o);
  const std::string channel = name.str();
  EXPECT_EXIT(in_unprivileged_child([&] {
                try {
                  LatestValueReader<StressPayload> reader{ReaderOptions(channel)};
                  return 1;
                } catch (const SystemError& e) {
                  const std::string what = e.what();
                  const bool ok =
                      e.error_number() == EACCES && what.find(channel) != std::string::npos &&
                      what.find("shm_open(O_RDONLY) failed: Permission denied") != std::string::npos;
                  return ok ? 0 : 2;
                }
              }),
              ::testing::ExitedWithCode(0), "");
}

TEST_F(PermissionDenied, ProducerThatCannotReplaceTheOldSegmentThrows) {
  ScopedSegmentName name("eacces_w");
  WriterOptions o(name);
  o.mode = 0;
  { LatestValueWriter<StressPayload> writer(o); }  // leaves a mode-0000 segment behind
  const std::string channel = name.str();
  EXPECT_EXIT(in_unprivileged_child([&] {
                try {
                  LatestValueWriter<StressPayload> writer{WriterOptions(channel)};
                  return 1;
                } catch (const SystemError& e) {
                  const std::string what = e.what();
                  return e.error_number() == EACCES && what.find("shm_open(O_RDWR)") != std::string::npos ? 0
                                                                                                          : 2;
                }
              }),
              ::testing::ExitedWithCode(0), "");
}

TEST_F(PermissionDenied, RingConsumerSetupThrowsToo) {
  ScopedSegmentName name("eacces_r");
  WriterOptions o(name);
  o.mode = 0;
  RingWriter<StressMessage> writer(o);
  const std::string channel = name.str();
  EXPECT_EXIT(in_unprivileged_child([&] {
                try {
                  RingReader<StressMessage> reader{ReaderOptions(channel)};
                  return 1;
                } catch (const SystemError& e) {
                  return e.error_number() == EACCES ? 0 : 2;
                }
              }),
              ::testing::ExitedWithCode(0), "");
}

}  // namespace
}  // namespace softgrasp::ipc
