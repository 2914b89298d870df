#pragma once
// The traffic of can_socketcan_check, shared with the unit tests: the frames
// it sends, the receive filter of its second channel, and what a trace of one
// run holds. The unit tests send the same frames over the virtual bus and
// decode a candump log of them with these expectations; in the test guest a
// candump log recorded on vcan0 during the check decodes the same way.

#include <cstdint>
#include <vector>

#include "softgrasp/can/can_frame.hpp"
#include "softgrasp/can/socketcan_channel.hpp"

namespace softgrasp::can::check {

inline CanFrame data_frame(std::uint32_t id, bool extended, std::uint8_t length) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.dlc = length;
  for (std::uint8_t i = 0; i < length; ++i) f.data[i] = static_cast<std::uint8_t>((length << 4) | i);
  if (length == 8) f.data[7] = 0xFF;
  return f;
}

inline CanFrame remote_frame(std::uint32_t id, bool extended, std::uint8_t length) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.kind = FrameKind::kRemote;
  f.dlc = length;
  return f;
}

/// The filtered channel takes standard ids 0x100-0x1FF and extended ids 0x18FFxxxx.
inline std::vector<ReceiveFilter> check_filters() {
  return {ReceiveFilter{.id = 0x100, .mask = 0x700, .extended = false, .invert = false},
          ReceiveFilter{.id = 0x18FF0000, .mask = 0x1FFF0000, .extended = true, .invert = false}};
}

/// The same rule as check_filters(), in code.
inline bool passes_check_filter(const CanFrame& f) {
  if (f.kind == FrameKind::kError) return true;  // error frames are not filtered by id
  return f.extended ? (f.id & 0x1FFF0000U) == 0x18FF0000U : (f.id & 0x700U) == 0x100U;
}

/// What the check sends, in order: data frames of 0-8 bytes, standard and
/// extended, that pass and that do not pass the filter; an extended frame
/// with a small id (the filter's format bit holds it back); remote frames of
/// both formats with and without a length.
inline std::vector<CanFrame> check_frames() {
  std::vector<CanFrame> frames;
  for (std::uint8_t n = 0; n <= 8; ++n) {
    frames.push_back(data_frame(0x100U + n, false, n));
    frames.push_back(data_frame(0x200U + n, false, n));
    frames.push_back(data_frame(0x18FF0000U + n, true, n));
    frames.push_back(data_frame(0x18FE0000U + n, true, n));
  }
  frames.push_back(data_frame(0x105, true, 3));
  frames.push_back(remote_frame(0x150, false, 0));
  frames.push_back(remote_frame(0x151, false, 4));
  frames.push_back(remote_frame(0x18FF0100, true, 8));
  frames.push_back(remote_frame(0x250, false, 2));
  frames.push_back(remote_frame(0x18FE0100, true, 0));
  return frames;
}

/// The frame sent while the other channel waits in wait_readable.
inline CanFrame wake_frame() { return data_frame(0x1AA, false, 2); }

/// A frame of the check (not an error frame; other traffic on the bus is not the check's).
inline bool is_check_traffic(const CanFrame& f) {
  if (f.kind == FrameKind::kError) return false;
  if (same_bytes(f, wake_frame())) return true;
  for (const CanFrame& c : check_frames()) {
    if (c.id == f.id && c.extended == f.extended) return true;
  }
  return false;
}

/// A trace of one run: check_frames() sent by the filtered channel, then by
/// the unfiltered one, then wake_frame() (error frames aside).
inline std::vector<CanFrame> expected_check_trace() {
  std::vector<CanFrame> trace = check_frames();
  const std::vector<CanFrame> again = check_frames();
  trace.insert(trace.end(), again.begin(), again.end());
  trace.push_back(wake_frame());
  return trace;
}

}  // namespace softgrasp::can::check
