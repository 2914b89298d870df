// Writer and reader in two separate processes, flat out, bounded by time
// (a few seconds) and count (3 million updates): every payload the reader
// accepts must be intact and match its slot sequence.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <string>

#include "e2e_support.hpp"
#include "ipc_test_support.hpp"

namespace softgrasp::ipc {
namespace {

// Floors that show the two processes raced and reads were accepted and
// checked word by word, not a speed target: how many of the reader's
// attempts find a complete write depends on the machine's load and on a
// sanitizer's slowdown of the writer's copy (ASan on a 2-core VM: 371 to
// 9,341 accepted of ~200,000-400,000 reads in the 3 s; release: >10^5).
constexpr long long kMinReaderAccepted = 50;
constexpr long long kMinWriterUpdates = 10'000;

using namespace std::chrono_literals;
using testing::ChildProcess;
using testing::parse_fields;
using testing::peer;
using testing::ScopedSegmentName;

TEST(E2eStress, SeparateWriterAndReaderProcessesAcceptNoCorruptPayload) {
  ScopedSegmentName name("stress");
  ChildProcess writer(
      peer({"write-latest", "--name", name, "--duration-ms", "3000", "--max-updates", "3000000"}));
  ASSERT_TRUE(writer.wait_for_line("ready", 5s).has_value());
  ChildProcess reader(peer({"read-latest", "--name", name, "--duration-ms", "2500", "--stale-ms", "100"}));
  const auto rdone = reader.wait_for_line("done", 15s);
  const auto wdone = writer.wait_for_line("done", 15s);
  ASSERT_TRUE(rdone.has_value());
  ASSERT_TRUE(wdone.has_value());
  auto r = parse_fields(*rdone);
  auto w = parse_fields(*wdone);
  std::printf(
      "[ stress ] writer updates=%lld | reader reads=%lld accepted=%lld busy=%lld retries(torn attempts "
      "discarded)=%lld torn=%lld corrupt=%lld mismatched=%lld\n",
      static_cast<long long>(w["updates"]), static_cast<long long>(r["reads"]),
      static_cast<long long>(r["updated"]), static_cast<long long>(r["busy"]),
      static_cast<long long>(r["retries"]), static_cast<long long>(r["torn"]),
      static_cast<long long>(r["corrupt"]), static_cast<long long>(r["mismatched"]));
  RecordProperty("writer_updates", std::to_string(w["updates"]));
  RecordProperty("reader_accepted", std::to_string(r["updated"]));
  RecordProperty("reader_retries", std::to_string(r["retries"]));
  EXPECT_EQ(r["corrupt"], 0);
  EXPECT_EQ(r["mismatched"], 0);
  EXPECT_EQ(r["backwards"], 0);
  // r["torn"] is not asserted: a writer descheduled mid-write for longer
  // than --stale-ms is (correctly) reported torn on a loaded machine.
  EXPECT_GT(r["updated"], kMinReaderAccepted);
  EXPECT_GT(w["updates"], kMinWriterUpdates);
  EXPECT_EQ(reader.wait(), 0);
  EXPECT_EQ(writer.wait(), 0);
}

}  // namespace
}  // namespace softgrasp::ipc
