#pragma once
// CAN traces in candump's log format (`candump -L`, can-utils), so a trace
// recorded on the virtual bus and one recorded by candump on a real or
// virtual interface are read, written and compared by the same code:
//
//   (1700000000.123456) can0 123#DEADBEEF     standard id: 3 hex digits
//   (1700000000.123457) can0 1F334455#0102    extended id: 8 hex digits
//   (1700000000.123458) can0 123#R            remote frame, length 0
//   (1700000000.123459) can0 123#R4           remote frame, length 4
//   (1700000000.123460) can0 20000040#0000000000000000   error frame (CAN_ERR_FLAG | class)
//
// Hex digits are written upper case and read in either case; data bytes may
// be separated by '.' when read (candump's input syntax). The time is
// CanFrame::time_ns as written by the recorder: candump writes wall-clock
// time, the virtual bus its bus clock; the writer keeps microseconds
// (truncating), comparisons ignore time. An error frame's `extended` flag is
// not in the format (candump prints CAN_ERR_FLAG | class only): it reads
// back false. CAN FD (`##`) and len8_dlc (`_X`) frames are refused.
//
// Not for the real-time path: every function here allocates.

#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "softgrasp/can/can_frame.hpp"

namespace softgrasp::can {

/// One line of a trace: the interface it was seen on and the frame (time_ns: the line's time).
struct TracedFrame {
  std::string interface;
  CanFrame frame;
};

/// The frame part of a line: "123#DEADBEEF", "1F334455#R2". Also what tests print for a frame.
[[nodiscard]] std::string frame_text(const CanFrame& frame);
/// One line without its newline: "(1700000000.123456) can0 123#DEADBEEF".
[[nodiscard]] std::string trace_line(const CanFrame& frame, std::string_view interface);

/// Writes one line per frame, each ending in '\n'.
void write_trace(std::ostream& out, std::span<const CanFrame> frames, std::string_view interface);
void write_trace(std::ostream& out, std::span<const TracedFrame> frames);

/// Parses a trace (untrusted text). Blank lines are skipped, "\r\n" ends a
/// line as "\n" does; an empty text is an empty trace. Throws
/// core::InputError "<source>:<line>: <field>: <what was expected>, got '<token>'"
/// (field: time, interface, frame, id, data, remote length).
[[nodiscard]] std::vector<TracedFrame> parse_trace(std::string_view text, std::string_view source);

/// Largest trace file read_trace_file reads: 256 MiB, about 6 million frames
/// at candump's 40-odd bytes a line, hours of a 1 kHz arm bus.
inline constexpr std::size_t kMaxTraceFileBytes = std::size_t{256} << 20;

/// parse_trace of a file's bytes; core::InputError if it cannot be read.
[[nodiscard]] std::vector<TracedFrame> read_trace_file(const std::filesystem::path& path);

/// The frames of a trace, in order.
[[nodiscard]] std::vector<CanFrame> frames_of(std::span<const TracedFrame> trace);

/// The frames `keep` returns true for, in order.
template <class Predicate>
[[nodiscard]] std::vector<CanFrame> frames_matching(std::span<const CanFrame> frames, Predicate keep) {
  std::vector<CanFrame> out;
  for (const CanFrame& f : frames) {
    if (keep(f)) out.push_back(f);
  }
  return out;
}

/// Empty if `actual` has the same frames as `expected` in the same order,
/// byte for byte (same_bytes: time ignored); otherwise what differs first:
/// "frame 3: expected 123#01, got 123#02" or "expected 5 frames, got 4 (first missing: 124#)".
[[nodiscard]] std::string trace_difference(std::span<const CanFrame> expected,
                                           std::span<const CanFrame> actual);

}  // namespace softgrasp::can
