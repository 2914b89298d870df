// A writer process built with another payload layout or type: the reader
// process reports incompatible (which field, expected vs found) and picks up
// a compatible writer later without being restarted.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <string>

#include "e2e_support.hpp"
#include "ipc_test_support.hpp"

namespace softgrasp::ipc {
namespace {

using namespace std::chrono_literals;
using testing::ChildProcess;
using ::testing::HasSubstr;
using testing::parse_fields;
using testing::peer;
using testing::poll_until;
using testing::ScopedSegmentName;
using testing::StressPayload;
using testing::Verified;

TEST(E2eLayoutMismatch, IncompatibleWritersAreRefusedThenACompatibleOneIsPickedUp) {
  ScopedSegmentName name("mismatch");
  ReaderOptions o(name);
  o.stale_after_ns = 50'000'000;
  o.reattach_interval_ns = 1'000'000;
  LatestValueReader<StressPayload> reader(o);
  Verified verified;

  struct Case {
    const char* payload;
    HeaderField field;
    const char* message;
  };
  std::uint64_t generation = 0;
  for (const Case& c :
       {Case{"v2", HeaderField::kPayloadLayoutVersion, "payload_layout_version: expected 1, found 2"},
        Case{"other", HeaderField::kPayloadTypeId,
             "payload_type_id: expected 0x5347f001, found 0x5347f002"}}) {
    SCOPED_TRACE(c.payload);
    ChildProcess writer(peer({"write-latest", "--name", name, "--payload", c.payload, "--duration-ms", "3000",
                              "--period-us", "1000"}));
    const auto ready = writer.wait_for_line("ready", 5s);
    ASSERT_TRUE(ready.has_value());
    EXPECT_EQ(static_cast<std::uint64_t>(parse_fields(*ready)["gen"]), ++generation);
    const ReadInfo r =
        poll_until(reader, verified, 2s, [](const ReadInfo& i) { return i.status == Status::kIncompatible; });
    ASSERT_EQ(r.status, Status::kIncompatible) << reader.status_message();
    ASSERT_TRUE(reader.incompatibility().has_value());
    EXPECT_EQ(reader.incompatibility()->field, c.field);
    EXPECT_THAT(reader.status_message(), HasSubstr(c.message));
    writer.kill(SIGKILL);
    writer.wait();
  }

  ChildProcess writer(peer({"write-latest", "--name", name, "--duration-ms", "3000", "--period-us", "100"}));
  ASSERT_TRUE(writer.wait_for_line("ready", 5s).has_value());
  const ReadInfo r = poll_until(reader, verified, 2s,
                                [](const ReadInfo& i) { return i.status == Status::kFresh && i.updated; });
  EXPECT_EQ(r.status, Status::kFresh) << reader.status_message();
  EXPECT_EQ(r.generation, 3u);
  EXPECT_EQ(verified.corrupt, 0u);
  EXPECT_EQ(verified.mismatched, 0u);
}

}  // namespace
}  // namespace softgrasp::ipc
