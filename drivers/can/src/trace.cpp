#include "softgrasp/can/trace.hpp"

#include <linux/can.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <ostream>

#include "softgrasp/core/line_scanner.hpp"
#include "softgrasp/core/text.hpp"

namespace softgrasp::can {
namespace {

constexpr std::int64_t kNsPerSecond = 1'000'000'000;
/// The largest whole second whose nanoseconds fit an int64.
constexpr std::uint64_t kMaxSeconds = 9'223'372'035;

int hex_value(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

std::string got(std::string_view token) { return ", got " + core::quote_token(token); }

std::int64_t parse_time(const core::LineScanner& scan, std::string_view token) {
  const std::string expected = "time: expected (seconds.fraction), e.g. (1700000000.123456)";
  if (token.size() < 3 || token.front() != '(' || token.back() != ')') scan.fail(expected + got(token));
  const std::string_view inside = token.substr(1, token.size() - 2);
  const std::size_t dot = inside.find('.');
  if (dot == std::string_view::npos) scan.fail(expected + got(token));
  const std::string_view whole = inside.substr(0, dot);
  const std::string_view fraction = inside.substr(dot + 1);
  const auto digits = [](std::string_view s) {
    return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (!digits(whole) || !digits(fraction)) scan.fail(expected + got(token));
  if (fraction.size() > 9) scan.fail("time: more than 9 fractional digits (nanoseconds)" + got(token));
  std::uint64_t seconds = 0;
  const auto [end, error] = std::from_chars(whole.data(), whole.data() + whole.size(), seconds);
  if (error != std::errc{} || end != whole.data() + whole.size() || seconds > kMaxSeconds) {
    scan.fail("time: seconds out of range (at most " + std::to_string(kMaxSeconds) + ")" + got(token));
  }
  std::int64_t ns = 0;
  for (std::size_t i = 0; i < 9; ++i) ns = ns * 10 + (i < fraction.size() ? fraction[i] - '0' : 0);
  return static_cast<std::int64_t>(seconds) * kNsPerSecond + ns;
}

/// The identifier: 3 hex digits (standard) or 8 (extended, or an error frame's CAN_ERR_FLAG | class).
void parse_id(const core::LineScanner& scan, std::string_view token, CanFrame& frame) {
  if (token.size() != 3 && token.size() != 8) {
    scan.fail("id: expected 3 hex digits (standard) or 8 (extended)" + got(token));
  }
  std::uint32_t value = 0;
  for (const char c : token) {
    const int v = hex_value(c);
    if (v < 0) scan.fail("id: expected hex digits" + got(token));
    value = (value << 4) | static_cast<std::uint32_t>(v);
  }
  if (token.size() == 3) {
    if (value > CAN_SFF_MASK) scan.fail("id: a standard (3-digit) id is at most 7FF" + got(token));
    frame.id = value;
    return;
  }
  if ((value & CAN_ERR_FLAG) != 0 && (value & (CAN_EFF_FLAG | CAN_RTR_FLAG)) == 0) {
    frame.kind = FrameKind::kError;
    frame.id = value & CAN_ERR_MASK;
    return;
  }
  if (value > CAN_EFF_MASK) {
    scan.fail("id: an extended (8-digit) id is at most 1FFFFFFF, an error frame's 2xxxxxxx" + got(token));
  }
  frame.extended = true;
  frame.id = value;
}

void parse_data(const core::LineScanner& scan, std::string_view token, CanFrame& frame) {
  if (!token.empty() && (token.front() == 'R' || token.front() == 'r')) {
    if (frame.kind == FrameKind::kError)
      scan.fail("data: an error frame cannot be a remote frame" + got(token));
    frame.kind = FrameKind::kRemote;
    if (token.size() == 1) return;
    if (token.size() != 2 || token[1] < '0' || token[1] > '8') {
      scan.fail("remote length: expected R or R0 to R8 (a length of at most 8)" + got(token));
    }
    frame.dlc = static_cast<std::uint8_t>(token[1] - '0');
    return;
  }
  std::size_t count = 0;
  for (std::size_t i = 0; i < token.size();) {
    if (token[i] == '.') {
      ++i;
      continue;
    }
    if (token[i] == '_') scan.fail("data: len8_dlc suffix (_X) is not supported" + got(token));
    if (i + 1 >= token.size() || token[i + 1] == '.') {
      scan.fail("data: expected pairs of hex digits (an odd digit is left over)" + got(token));
    }
    const int hi = hex_value(token[i]);
    const int lo = hex_value(token[i + 1]);
    if (hi < 0 || lo < 0) scan.fail("data: expected pairs of hex digits" + got(token));
    if (count == CanFrame::kMaxDataLength) {
      scan.fail("data: more than 8 bytes (a classic CAN frame's dlc is at most 8)" + got(token));
    }
    frame.data[count++] = static_cast<std::uint8_t>((hi << 4) | lo);
    i += 2;
  }
  frame.dlc = static_cast<std::uint8_t>(count);
}

CanFrame parse_frame(const core::LineScanner& scan, std::string_view token) {
  const std::size_t hash = token.find('#');
  if (hash == std::string_view::npos)
    scan.fail("frame: expected <id>#<data>, e.g. 123#DEADBEEF" + got(token));
  const std::string_view data = token.substr(hash + 1);
  if (!data.empty() && data.front() == '#')
    scan.fail("frame: CAN FD frames (##) are not supported" + got(token));
  CanFrame frame;
  parse_id(scan, token.substr(0, hash), frame);
  parse_data(scan, data, frame);
  return frame;
}

}  // namespace

std::string frame_text(const CanFrame& frame) {
  char buffer[32];
  int n = 0;
  if (frame.kind == FrameKind::kError) {
    n = std::snprintf(buffer, sizeof buffer, "%08X#", (frame.id & CAN_ERR_MASK) | CAN_ERR_FLAG);
  } else if (frame.extended) {
    n = std::snprintf(buffer, sizeof buffer, "%08X#", frame.id & CAN_EFF_MASK);
  } else {
    n = std::snprintf(buffer, sizeof buffer, "%03X#", frame.id & CAN_SFF_MASK);
  }
  std::string text(buffer, static_cast<std::size_t>(n));
  const std::size_t length = std::min<std::size_t>(frame.dlc, CanFrame::kMaxDataLength);
  if (frame.kind == FrameKind::kRemote) {
    text += 'R';
    if (length > 0) text += static_cast<char>('0' + length);
    return text;
  }
  static constexpr char kHex[] = "0123456789ABCDEF";
  for (std::size_t i = 0; i < length; ++i) {
    text += kHex[frame.data[i] >> 4];
    text += kHex[frame.data[i] & 0xF];
  }
  return text;
}

std::string trace_line(const CanFrame& frame, std::string_view interface) {
  const std::int64_t t = std::max<std::int64_t>(frame.time_ns, 0);
  char stamp[40];
  std::snprintf(stamp, sizeof stamp, "(%010lld.%06lld) ", static_cast<long long>(t / kNsPerSecond),
                static_cast<long long>((t % kNsPerSecond) / 1000));
  std::string line = stamp;
  line += interface;
  line += ' ';
  line += frame_text(frame);
  return line;
}

void write_trace(std::ostream& out, std::span<const CanFrame> frames, std::string_view interface) {
  for (const CanFrame& f : frames) out << trace_line(f, interface) << '\n';
}

void write_trace(std::ostream& out, std::span<const TracedFrame> frames) {
  for (const TracedFrame& f : frames) out << trace_line(f.frame, f.interface) << '\n';
}

std::vector<TracedFrame> parse_trace(std::string_view text, std::string_view source) {
  core::LineScanner scan(text, std::string(source));
  std::vector<TracedFrame> trace;
  while (scan.next()) {
    const auto tokens = scan.tokens();
    if (tokens.size() != 3) {
      scan.fail("expected 3 fields, (seconds.fraction) interface frame, got " +
                std::to_string(tokens.size()) + ": " + core::quote_token(scan.line()));
    }
    if (!core::is_printable(tokens[1])) scan.fail("interface: expected a printable name" + got(tokens[1]));
    TracedFrame traced;
    traced.frame = parse_frame(scan, tokens[2]);
    traced.frame.time_ns = parse_time(scan, tokens[0]);
    traced.interface = std::string(tokens[1]);
    trace.push_back(std::move(traced));
  }
  return trace;
}

std::vector<TracedFrame> read_trace_file(const std::filesystem::path& path) {
  const std::string text = core::read_file(path, "CAN trace", kMaxTraceFileBytes);
  return parse_trace(text, path.string());
}

std::vector<CanFrame> frames_of(std::span<const TracedFrame> trace) {
  std::vector<CanFrame> frames;
  frames.reserve(trace.size());
  for (const TracedFrame& t : trace) frames.push_back(t.frame);
  return frames;
}

std::string trace_difference(std::span<const CanFrame> expected, std::span<const CanFrame> actual) {
  const std::size_t common = std::min(expected.size(), actual.size());
  for (std::size_t i = 0; i < common; ++i) {
    if (!same_bytes(expected[i], actual[i])) {
      return "frame " + std::to_string(i) + ": expected " + frame_text(expected[i]) + ", got " +
             frame_text(actual[i]);
    }
  }
  if (expected.size() == actual.size()) return "";
  std::string text =
      "expected " + std::to_string(expected.size()) + " frames, got " + std::to_string(actual.size());
  if (expected.size() > actual.size()) return text + " (first missing: " + frame_text(expected[common]) + ")";
  return text + " (first extra: " + frame_text(actual[common]) + ")";
}

}  // namespace softgrasp::can
