#include "softgrasp/canopen/sdo_client.hpp"

#include <algorithm>

#include "little_endian.hpp"

namespace softgrasp::canopen {

std::string_view to_string(SdoStatus status) noexcept {
  switch (status) {
    case SdoStatus::kIdle:
      return "idle";
    case SdoStatus::kBusy:
      return "busy";
    case SdoStatus::kDone:
      return "done";
    case SdoStatus::kAborted:
      return "aborted";
    case SdoStatus::kTimedOut:
      return "timed out";
    case SdoStatus::kProtocolError:
      return "protocol error";
  }
  return "unknown";
}

SdoClient::SdoClient(NodeId node, std::int64_t timeout_ns) noexcept : node_(node), timeout_ns_(timeout_ns) {}

void SdoClient::begin(std::uint16_t index, std::uint8_t sub, std::int64_t now_ns) noexcept {
  status_ = SdoStatus::kBusy;
  index_ = index;
  sub_ = sub;
  toggle_ = false;
  restart_timer_ = false;
  deadline_ns_ = now_ns + timeout_ns_;
  abort_code_ = SdoAbort{};
  abort_origin_ = SdoAbortOrigin::kNone;
  position_ = 0;
  indicated_ = 0;
  size_indicated_ = false;
  has_request_ = false;
}

bool SdoClient::start_upload(std::uint16_t index, std::uint8_t sub, std::int64_t now_ns) noexcept {
  if (busy()) return false;
  begin(index, sub, now_ns);
  upload_ = true;
  length_ = 0;
  phase_ = Phase::kUploadInitiate;
  queue({sdo::kClientInitiateUpload, static_cast<std::uint8_t>(index), static_cast<std::uint8_t>(index >> 8),
         sub, 0, 0, 0, 0});
  return true;
}

bool SdoClient::start_download(std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> bytes,
                               std::int64_t now_ns) noexcept {
  if (busy() || bytes.empty() || bytes.size() > kMaxBytes) return false;
  begin(index, sub, now_ns);
  upload_ = false;
  std::copy(bytes.begin(), bytes.end(), buffer_.begin());
  length_ = bytes.size();
  phase_ = Phase::kDownloadInitiate;
  std::array<std::uint8_t, 8> out{
      0, static_cast<std::uint8_t>(index), static_cast<std::uint8_t>(index >> 8), sub, 0, 0, 0, 0};
  if (length_ <= 4) {
    // Expedited with the size indicated: n = 4 - length bytes of 4..7 unused.
    const auto unused = static_cast<std::uint8_t>(4 - length_);
    out[0] = static_cast<std::uint8_t>(sdo::kClientInitiateDownload | (unused << 2) | sdo::kExpedited |
                                       sdo::kSizeIndicated);
    std::copy(bytes.begin(), bytes.end(), out.begin() + 4);
  } else {
    out[0] = sdo::kClientInitiateDownload | sdo::kSizeIndicated;
    detail::store_le(&out[4], static_cast<std::uint32_t>(length_), 4);
  }
  queue(out);
  return true;
}

void SdoClient::queue(const std::array<std::uint8_t, 8>& bytes) noexcept {
  request_ = can::CanFrame{};
  request_.id = cob::sdo_request(node_);
  request_.dlc = 8;
  request_.data = bytes;
  has_request_ = true;
}

bool SdoClient::take_request(can::CanFrame& frame) noexcept {
  if (!has_request_) return false;
  frame = request_;
  has_request_ = false;
  return true;
}

void SdoClient::finish(SdoStatus status) noexcept {
  status_ = status;
  phase_ = Phase::kNone;
}

void SdoClient::fail(SdoStatus status, SdoAbort code) noexcept {
  std::array<std::uint8_t, 8> out{sdo::kAbort,
                                  static_cast<std::uint8_t>(index_),
                                  static_cast<std::uint8_t>(index_ >> 8),
                                  sub_,
                                  0,
                                  0,
                                  0,
                                  0};
  detail::store_le(&out[4], static_cast<std::uint32_t>(code), 4);
  queue(out);
  abort_code_ = code;
  abort_origin_ = SdoAbortOrigin::kClient;
  finish(status);
}

void SdoClient::abort(SdoAbort code) noexcept {
  if (busy()) fail(SdoStatus::kAborted, code);
}

void SdoClient::poll(std::int64_t now_ns) noexcept {
  if (!busy()) return;
  if (restart_timer_) {
    restart_timer_ = false;
    deadline_ns_ = now_ns + timeout_ns_;
    return;
  }
  if (now_ns >= deadline_ns_) fail(SdoStatus::kTimedOut, SdoAbort::kTimedOut);
}

bool SdoClient::same_object(const can::CanFrame& frame) const noexcept {
  const auto index = static_cast<std::uint16_t>(frame.data[1] | (frame.data[2] << 8));
  return index == index_ && frame.data[3] == sub_;
}

void SdoClient::on_frame(const can::CanFrame& frame) noexcept {
  if (!busy() || frame.kind != can::FrameKind::kData || frame.extended ||
      frame.id != cob::sdo_response(node_) || frame.dlc == 0) {
    return;
  }
  const std::uint8_t command = frame.data[0];
  if ((command & sdo::kSpecifierMask) == sdo::kAbort) {
    abort_code_ = static_cast<SdoAbort>(detail::load_le(&frame.data[4], 4));
    abort_origin_ = SdoAbortOrigin::kServer;
    finish(SdoStatus::kAborted);
    return;
  }
  restart_timer_ = true;
  switch (phase_) {
    case Phase::kUploadInitiate:
      on_upload_initiate(frame);
      break;
    case Phase::kUploadSegment:
      on_upload_segment(frame);
      break;
    case Phase::kDownloadInitiate:
      on_download_initiate(frame);
      break;
    case Phase::kDownloadSegment:
      on_download_segment(frame);
      break;
    case Phase::kNone:
      break;
  }
}

void SdoClient::on_upload_initiate(const can::CanFrame& frame) noexcept {
  const std::uint8_t command = frame.data[0];
  if ((command & sdo::kSpecifierMask) != sdo::kServerInitiateUpload) {
    fail(SdoStatus::kAborted, SdoAbort::kInvalidCommandSpecifier);
    return;
  }
  if (!same_object(frame)) {
    fail(SdoStatus::kProtocolError, SdoAbort::kGeneralError);
    return;
  }
  size_indicated_ = (command & sdo::kSizeIndicated) != 0;
  if ((command & sdo::kExpedited) != 0) {
    // Without the size indicated, the 4 data bytes are all the object's.
    length_ = size_indicated_ ? 4U - sdo::expedited_unused(command) : 4U;
    std::copy_n(frame.data.begin() + 4, length_, buffer_.begin());
    finish(SdoStatus::kDone);
    return;
  }
  if (size_indicated_) {
    indicated_ = detail::load_le(&frame.data[4], 4);
    if (indicated_ > kMaxBytes) {
      fail(SdoStatus::kAborted, SdoAbort::kOutOfMemory);
      return;
    }
  }
  phase_ = Phase::kUploadSegment;
  toggle_ = false;
  queue_upload_segment_request();
}

void SdoClient::queue_upload_segment_request() noexcept {
  queue({static_cast<std::uint8_t>(sdo::kClientUploadSegment | (toggle_ ? sdo::kToggle : 0)), 0, 0, 0, 0, 0,
         0, 0});
}

bool SdoClient::segment_ok(std::uint8_t command, std::uint8_t specifier) noexcept {
  if ((command & sdo::kSpecifierMask) != specifier) {
    fail(SdoStatus::kAborted, SdoAbort::kInvalidCommandSpecifier);
    return false;
  }
  if (((command & sdo::kToggle) != 0) != toggle_) {
    fail(SdoStatus::kAborted, SdoAbort::kToggleBitNotAlternated);
    return false;
  }
  return true;
}

void SdoClient::on_upload_segment(const can::CanFrame& frame) noexcept {
  const std::uint8_t command = frame.data[0];
  if (!segment_ok(command, sdo::kServerUploadSegment)) return;
  const std::size_t n = 7U - sdo::segment_unused(command);
  if (length_ + n > kMaxBytes) {
    fail(SdoStatus::kAborted, SdoAbort::kOutOfMemory);
    return;
  }
  std::copy_n(frame.data.begin() + 1, n, buffer_.begin() + static_cast<std::ptrdiff_t>(length_));
  length_ += n;
  if ((command & sdo::kLastSegment) != 0) {
    if (size_indicated_ && length_ != indicated_) {
      fail(SdoStatus::kProtocolError, SdoAbort::kGeneralError);
      return;
    }
    finish(SdoStatus::kDone);
    return;
  }
  toggle_ = !toggle_;
  queue_upload_segment_request();
}

void SdoClient::on_download_initiate(const can::CanFrame& frame) noexcept {
  if ((frame.data[0] & sdo::kSpecifierMask) != sdo::kServerInitiateDownload) {
    fail(SdoStatus::kAborted, SdoAbort::kInvalidCommandSpecifier);
    return;
  }
  if (!same_object(frame)) {
    fail(SdoStatus::kProtocolError, SdoAbort::kGeneralError);
    return;
  }
  if (length_ <= 4) {
    finish(SdoStatus::kDone);
    return;
  }
  phase_ = Phase::kDownloadSegment;
  toggle_ = false;
  queue_download_segment();
}

void SdoClient::queue_download_segment() noexcept {
  const std::size_t n = std::min<std::size_t>(7, length_ - position_);
  const bool last = position_ + n == length_;
  std::array<std::uint8_t, 8> out{};
  out[0] = static_cast<std::uint8_t>(sdo::kClientDownloadSegment | (toggle_ ? sdo::kToggle : 0) |
                                     ((7 - n) << 1) | (last ? sdo::kLastSegment : 0));
  std::copy_n(buffer_.begin() + static_cast<std::ptrdiff_t>(position_), n, out.begin() + 1);
  position_ += n;
  queue(out);
}

void SdoClient::on_download_segment(const can::CanFrame& frame) noexcept {
  const std::uint8_t command = frame.data[0];
  if (!segment_ok(command, sdo::kServerDownloadSegment)) return;
  if (position_ == length_) {
    finish(SdoStatus::kDone);
    return;
  }
  toggle_ = !toggle_;
  queue_download_segment();
}

}  // namespace softgrasp::canopen
