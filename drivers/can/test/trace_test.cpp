#include "softgrasp/can/trace.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

#include "check_traffic.hpp"
#include "softgrasp/can/error_frame.hpp"
#include "softgrasp/can/virtual_bus.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::can {
namespace {

using ::testing::HasSubstr;

CanFrame extended(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  CanFrame f = make_frame(0, bytes);
  f.id = id;
  f.extended = true;
  return f;
}

std::string parse_error(std::string_view text) {
  try {
    (void)parse_trace(text, "x.log");
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Trace, FramesAreWrittenAsCandumpWritesThem) {
  EXPECT_EQ(frame_text(make_frame(0x123, {0xDE, 0xAD, 0xBE, 0xEF})), "123#DEADBEEF");
  EXPECT_EQ(frame_text(make_frame(0x0, {})), "000#");
  EXPECT_EQ(frame_text(extended(0x1F334455, {0x01, 0x02})), "1F334455#0102");
  EXPECT_EQ(frame_text(extended(0x5, {})), "00000005#");
  EXPECT_EQ(frame_text(check::remote_frame(0x123, false, 0)), "123#R");
  EXPECT_EQ(frame_text(check::remote_frame(0x123, false, 4)), "123#R4");
  EXPECT_EQ(frame_text(check::remote_frame(0x18FF0100, true, 8)), "18FF0100#R8");
  EXPECT_EQ(frame_text(make_error_frame(error_class::kBusOff)), "20000040#0000000000000000");
  EXPECT_EQ(frame_text(make_error_frame(error_class::kController, controller_error::kRxWarning)),
            "20000004#0004000000000000");
  CanFrame timed = make_frame(0x123, {0xDE, 0xAD, 0xBE, 0xEF});
  timed.time_ns = 1'700'000'000'123'456'789;
  EXPECT_EQ(trace_line(timed, "can0"), "(1700000000.123456) can0 123#DEADBEEF") << "microseconds, truncated";
  timed.time_ns = 42'000;
  EXPECT_EQ(trace_line(timed, "vcan0"), "(0000000000.000042) vcan0 123#DEADBEEF");
}

TEST(Trace, WriteThenParseGivesTheSameFramesAndTimes) {
  std::vector<CanFrame> frames = check::check_frames();
  frames.push_back(
      make_error_frame(error_class::kController | error_class::kCounters, controller_error::kTxPassive));
  for (std::size_t i = 0; i < frames.size(); ++i) {
    frames[i].time_ns = 1'700'000'000'000'000'000 + static_cast<std::int64_t>(i) * 1'000;
  }
  std::ostringstream out;
  write_trace(out, frames, "vcan0");
  const std::vector<TracedFrame> back = parse_trace(out.str(), "round-trip");
  ASSERT_EQ(back.size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(back[i].interface, "vcan0");
    EXPECT_TRUE(same_bytes(back[i].frame, frames[i])) << frame_text(frames[i]);
    EXPECT_EQ(back[i].frame.data, frames[i].data);
    EXPECT_EQ(back[i].frame.time_ns, frames[i].time_ns);
  }
  std::ostringstream again;
  write_trace(again, back);
  EXPECT_EQ(again.str(), out.str()) << "the traced frames write back to the same text";
}

TEST(Trace, TheCheckTrafficRecordedOnTheVirtualBusDecodesToTheExpectedTrace) {
  static std::int64_t now_ns = 1'000'000'000;
  VirtualBusOptions options;
  options.clock = []() noexcept { return now_ns += 1'000; };  // every read: 1 us later
  VirtualBus bus(options);
  auto open = bus.open_channel("open");
  auto filtered = bus.open_channel("filtered");
  std::vector<CanFrame> recorded;
  bus.record_to(&recorded);
  // What can_socketcan_check sends, in its order, plus traffic that is not the check's.
  ASSERT_EQ(open->send(make_frame(0x080, {})), IoStatus::kOk);  // a SYNC
  for (const CanFrame& f : check::check_frames()) ASSERT_EQ(filtered->send(f), IoStatus::kOk);
  ASSERT_EQ(open->send(make_frame(0x701, {0x05})), IoStatus::kOk);  // a heartbeat
  for (const CanFrame& f : check::check_frames()) ASSERT_EQ(open->send(f), IoStatus::kOk);
  ASSERT_EQ(open->send(check::wake_frame()), IoStatus::kOk);
  bus.set_bus_off(true);  // error frames reach the channels but are not bus traffic
  bus.set_bus_off(false);
  bus.record_to(nullptr);

  std::ostringstream out;
  write_trace(out, recorded, "vcan0");
  const std::vector<CanFrame> parsed = frames_of(parse_trace(out.str(), "virtual bus"));
  ASSERT_EQ(parsed.size(), recorded.size());
  EXPECT_EQ(trace_difference(recorded, parsed), "");
  for (std::size_t i = 0; i < parsed.size(); ++i) EXPECT_EQ(parsed[i].time_ns, recorded[i].time_ns);
  EXPECT_EQ(trace_difference(check::expected_check_trace(), frames_matching(parsed, check::is_check_traffic)),
            "");
  EXPECT_EQ(frames_matching(parsed, [](const CanFrame& f) { return f.id == 0x701; }).size(), 1U);
}

TEST(Trace, ACandumpLogOfTheCheckDecodesToTheExpectedTrace) {
  // A log in candump -L's format with other traffic around the check's
  // (README.md: how the file was made). In the test guest, `can_socketcan_check
  // --trace <log>` decodes the log candump recorded on vcan0 the same way.
  const auto shipped =
      read_trace_file(SOFTGRASP_SOURCE_DIR "/drivers/can/test/data/check_traffic_candump.log");
  const std::vector<CanFrame> frames = frames_of(shipped);
  EXPECT_GT(frames.size(), check::expected_check_trace().size()) << "the log has other traffic too";
  EXPECT_EQ(trace_difference(check::expected_check_trace(), frames_matching(frames, check::is_check_traffic)),
            "");
  for (const TracedFrame& t : shipped) EXPECT_EQ(t.interface, "vcan0");
}

TEST(Trace, TheParserReadsWhatCandumpAcceptsToo) {
  const auto t = parse_trace("(1.5) can0 1ab#de.ad.be.ef\n", "x.log");
  ASSERT_EQ(t.size(), 1U);
  EXPECT_EQ(t[0].frame.id, 0x1ABU);
  EXPECT_EQ(t[0].frame.time_ns, 1'500'000'000);
  EXPECT_TRUE(same_bytes(t[0].frame, make_frame(0x1AB, {0xDE, 0xAD, 0xBE, 0xEF})));
  EXPECT_THAT(parse_error("(2) vcan0 123#R\n"), HasSubstr("x.log:1: time:"));
  const auto padded = parse_trace("(1700000000.000001)  can0 00000123#\n", "x.log");
  ASSERT_EQ(padded.size(), 1U);
  EXPECT_TRUE(padded[0].frame.extended) << "8 digits: extended, whatever the value";
  EXPECT_EQ(padded[0].frame.id, 0x123U);
  const auto error = parse_trace("(1.000000) can0 20000004#0004000000000000\n", "x.log");
  ASSERT_EQ(error.size(), 1U);
  EXPECT_EQ(error[0].frame.kind, FrameKind::kError);
  EXPECT_EQ(bus_state_after(error[0].frame, BusState::kErrorActive), BusState::kErrorWarning);
}

TEST(Trace, CrlfBlankLinesAndAnEmptyFile) {
  const auto t = parse_trace("(1.0) can0 123#01\r\n\r\n(2.0) can0 124#\r\n", "x.log");
  ASSERT_EQ(t.size(), 2U);
  EXPECT_EQ(t[1].frame.id, 0x124U);
  EXPECT_EQ(t[1].interface, "can0");
  EXPECT_TRUE(parse_trace("", "x.log").empty());
  EXPECT_TRUE(parse_trace("\n\n  \r\n", "x.log").empty());
  EXPECT_EQ(parse_trace("(1.0) can0 123#01", "x.log").size(), 1U) << "no newline after the last line";
}

TEST(Trace, MalformedLinesNameTheLineAndTheField) {
  struct Case {
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"(1.0) can0", "x.log:1: expected 3 fields, (seconds.fraction) interface frame, got 2"},
      {"(1.0) can0 123#00 T", "x.log:1: expected 3 fields"},
      {"1700000000.1 can0 123#00",
       "x.log:1: time: expected (seconds.fraction), e.g. (1700000000.123456), got "
       "'1700000000.1'"},
      {"(17000a0000.1) can0 123#", "x.log:1: time: expected (seconds.fraction)"},
      {"(1.) can0 123#", "x.log:1: time: expected (seconds.fraction)"},
      {"(1.1234567891) can0 123#", "time: more than 9 fractional digits"},
      {"(99999999999.0) can0 123#", "time: seconds out of range"},
      {"(1.0) can0 123", "x.log:1: frame: expected <id>#<data>, e.g. 123#DEADBEEF, got '123'"},
      {"(1.0) can0 123##1", "frame: CAN FD frames (##) are not supported"},
      {"(1.0) can0 12#00", "x.log:1: id: expected 3 hex digits (standard) or 8 (extended), got '12'"},
      {"(1.0) can0 #00", "id: expected 3 hex digits"},
      {"(1.0) can0 12G#00", "id: expected hex digits, got '12G'"},
      {"(1.0) can0 800#00", "id: a standard (3-digit) id is at most 7FF, got '800'"},
      {"(1.0) can0 40000000#00", "id: an extended (8-digit) id is at most 1FFFFFFF"},
      {"(1.0) can0 A0000123#00", "id: an extended (8-digit) id is at most 1FFFFFFF"},
      {"(1.0) can0 123#0", "data: expected pairs of hex digits (an odd digit is left over), got '0'"},
      {"(1.0) can0 123#0.1", "data: expected pairs of hex digits (an odd digit is left over)"},
      {"(1.0) can0 123#0G", "data: expected pairs of hex digits, got '0G'"},
      {"(1.0) can0 123#001122334455667788",
       "data: more than 8 bytes (a classic CAN frame's dlc is at most 8)"},
      {"(1.0) can0 123#0011223344556677_9", "data: len8_dlc suffix (_X) is not supported"},
      {"(1.0) can0 123#R9", "remote length: expected R or R0 to R8 (a length of at most 8), got 'R9'"},
      {"(1.0) can0 123#RX", "remote length: expected R or R0 to R8"},
      {"(1.0) can0 123#R12", "remote length: expected R or R0 to R8"},
      {"(1.0) can0 20000040#R", "data: an error frame cannot be a remote frame"},
      {"(1.0) ca\x01n0 123#", "interface: expected a printable name, got 'ca\\x01n0'"},
      {"(1.0) can0 123#01\n(2.0) can0 124#zz\n", "x.log:2: data:"},
      {"(1.0) can0 123#01\r\n\r\n(2.0) can0 1234#\r\n", "x.log:3: id:"},
  };
  for (const Case& c : cases) EXPECT_THAT(parse_error(c.text), HasSubstr(c.message)) << c.text;
}

TEST(Trace, TraceDifferenceSaysWhatDiffersFirst) {
  const std::vector<CanFrame> a = {make_frame(0x1, {1}), make_frame(0x2, {2})};
  std::vector<CanFrame> b = a;
  b[0].time_ns = 99;
  EXPECT_EQ(trace_difference(a, b), "") << "time is not compared";
  b[1].data[0] = 3;
  EXPECT_EQ(trace_difference(a, b), "frame 1: expected 002#02, got 002#03");
  EXPECT_EQ(trace_difference(a, std::vector<CanFrame>{a[0]}),
            "expected 2 frames, got 1 (first missing: 002#02)");
  EXPECT_EQ(trace_difference(std::vector<CanFrame>{a[0]}, a),
            "expected 1 frames, got 2 (first extra: 002#02)");
  CanFrame ext = a[0];
  ext.extended = true;
  EXPECT_EQ(trace_difference(std::vector<CanFrame>{a[0]}, std::vector<CanFrame>{ext}),
            "frame 0: expected 001#01, got 00000001#01");
}

TEST(Trace, AMissingFileIsAnInputError) {
  EXPECT_THROW((void)read_trace_file("/nonexistent/trace.log"), core::InputError);
}

}  // namespace
}  // namespace softgrasp::can
