#pragma once
// A non-blocking SDO client for one server (CiA 301 §7.2.4): expedited and
// segmented upload and download, abort frames in both directions, a
// response timeout. Block transfer is not implemented (the arm's objects are
// at most a few bytes; the buffer holds kMaxBytes).
//
// The client never touches the bus. Each call that has something to send
// (start_*, on_frame, poll) leaves one request frame in an outbox the caller
// takes with take_request() and sends; SDO is a confirmed service, so at most
// one frame is ever outstanding. Frames from the server (id 0x580 + node) are
// fed with on_frame(); others are ignored.
//
// Timeout: measured from the request. start_* take the send time; after a
// response that calls for another request, the next poll() starts the clock
// again (so a caller that polls every cycle measures from that cycle). When
// it runs out, the client sends abort 0x05040000 and the transfer ends
// kTimedOut.
//
// How a transfer ends:
//  - kDone: uploaded bytes in data(), or the download confirmed;
//  - kAborted: the server sent an abort (origin kServer), or we did because
//    its frame broke the protocol in a way CiA 301 names (origin kClient):
//    toggle bit not alternated 0x05030000, unknown command specifier
//    0x05040001, more data than the buffer holds 0x05040005;
//  - kProtocolError: a reply that does not answer the request (another
//    index or sub-index, a segmented upload whose length differs from the
//    size the server indicated); we send abort 0x08000000 (general error);
//  - kTimedOut: we sent abort 0x05040000.
// abort_code() is the code on the wire for the last three.
//
// Real-time contract: nothing allocates, nothing throws; every method is
// noexcept and O(1) (a download copies its bytes into the client).

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "softgrasp/can/can_frame.hpp"
#include "softgrasp/canopen/protocol.hpp"

namespace softgrasp::canopen {

enum class SdoStatus : std::uint8_t {
  kIdle = 0,      ///< no transfer started yet
  kBusy,          ///< a transfer is under way
  kDone,          ///< finished: data() holds an upload's bytes
  kAborted,       ///< an abort frame was exchanged (abort_code(), abort_origin())
  kTimedOut,      ///< no response in time; abort 0x05040000 sent
  kProtocolError  ///< a reply that does not match the request; abort 0x08000000 sent
};

enum class SdoAbortOrigin : std::uint8_t {
  kNone = 0,
  kServer,  ///< the node sent the abort
  kClient,  ///< this client sent it
};

[[nodiscard]] std::string_view to_string(SdoStatus status) noexcept;

class SdoClient {
 public:
  /// Largest transfer, either direction. [bytes]
  static constexpr std::size_t kMaxBytes = 512;

  /// `timeout_ns`: how long to wait for each response. [ns]
  SdoClient(NodeId node, std::int64_t timeout_ns) noexcept;

  /// Starts reading index:sub. False (nothing sent) if a transfer is under
  /// way. `now_ns`: when the request will be sent. [ns]
  bool start_upload(std::uint16_t index, std::uint8_t sub, std::int64_t now_ns) noexcept;
  /// Starts writing `bytes` (1..kMaxBytes, little-endian as the object's
  /// type) to index:sub: expedited up to 4 bytes, segmented above. False if
  /// busy or the length is out of range.
  bool start_download(std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> bytes,
                      std::int64_t now_ns) noexcept;
  /// A frame from the bus; frames not from this server (0x580 + node) or
  /// arriving while no transfer is under way are ignored.
  void on_frame(const can::CanFrame& frame) noexcept;
  /// Checks the response timeout. [ns]
  void poll(std::int64_t now_ns) noexcept;
  /// Takes the frame to send, if any (at most one is pending).
  bool take_request(can::CanFrame& frame) noexcept;
  /// Ends a transfer from our side (abort `code` is sent); no-op when not busy.
  void abort(SdoAbort code) noexcept;

  [[nodiscard]] SdoStatus status() const noexcept { return status_; }
  [[nodiscard]] bool busy() const noexcept { return status_ == SdoStatus::kBusy; }
  [[nodiscard]] SdoAbort abort_code() const noexcept { return abort_code_; }
  [[nodiscard]] SdoAbortOrigin abort_origin() const noexcept { return abort_origin_; }
  /// The uploaded bytes (valid once kDone after an upload).
  [[nodiscard]] std::span<const std::uint8_t> data() const noexcept { return {buffer_.data(), length_}; }
  [[nodiscard]] NodeId node() const noexcept { return node_; }
  [[nodiscard]] std::uint16_t index() const noexcept { return index_; }
  [[nodiscard]] std::uint8_t sub_index() const noexcept { return sub_; }
  /// True if the last transfer started was an upload.
  [[nodiscard]] bool is_upload() const noexcept { return upload_; }

 private:
  enum class Phase : std::uint8_t {
    kNone,
    kUploadInitiate,
    kUploadSegment,
    kDownloadInitiate,
    kDownloadSegment,
  };

  void begin(std::uint16_t index, std::uint8_t sub, std::int64_t now_ns) noexcept;
  void queue(const std::array<std::uint8_t, 8>& bytes) noexcept;
  void queue_upload_segment_request() noexcept;
  void queue_download_segment() noexcept;
  void finish(SdoStatus status) noexcept;
  void fail(SdoStatus status, SdoAbort code) noexcept;
  void on_upload_initiate(const can::CanFrame& frame) noexcept;
  void on_upload_segment(const can::CanFrame& frame) noexcept;
  void on_download_initiate(const can::CanFrame& frame) noexcept;
  void on_download_segment(const can::CanFrame& frame) noexcept;
  /// A segment response's specifier and toggle; false (and aborted) if wrong.
  bool segment_ok(std::uint8_t command, std::uint8_t specifier) noexcept;
  [[nodiscard]] bool same_object(const can::CanFrame& frame) const noexcept;

  NodeId node_;
  std::int64_t timeout_ns_;
  SdoStatus status_ = SdoStatus::kIdle;
  Phase phase_ = Phase::kNone;
  bool upload_ = false;
  std::uint16_t index_ = 0;
  std::uint8_t sub_ = 0;
  bool toggle_ = false;
  bool restart_timer_ = false;
  std::int64_t deadline_ns_ = 0;
  SdoAbort abort_code_{};
  SdoAbortOrigin abort_origin_ = SdoAbortOrigin::kNone;
  std::array<std::uint8_t, kMaxBytes> buffer_{};
  std::size_t length_ = 0;     // upload: bytes received; download: bytes to send
  std::size_t position_ = 0;   // download: bytes sent
  std::size_t indicated_ = 0;  // upload: size the server indicated
  bool size_indicated_ = false;
  bool has_request_ = false;
  can::CanFrame request_{};
};

}  // namespace softgrasp::canopen
