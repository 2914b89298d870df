#include "sdo_server.hpp"

#include <algorithm>
#include <cstring>

namespace softgrasp::canopen_sim {

using canopen::SdoAbort;
namespace sdo = canopen::sdo;

namespace {

std::uint16_t request_index(const can::CanFrame& f) noexcept {
  return static_cast<std::uint16_t>(f.data[1] | (f.data[2] << 8));
}

}  // namespace

can::CanFrame sdo_abort_frame(canopen::NodeId node, std::uint16_t index, std::uint8_t sub,
                              SdoAbort code) noexcept {
  can::CanFrame f;
  f.id = canopen::cob::sdo_response(node);
  f.dlc = 8;
  f.data[0] = sdo::kAbort;
  put_le(&f.data[1], index, 2);
  f.data[3] = sub;
  put_le(&f.data[4], static_cast<std::uint32_t>(code), 4);
  return f;
}

SdoServer::SdoServer(const ObjectDictionary& od, SdoObjectAccess& access, canopen::NodeId node,
                     double timeout_s) noexcept
    : od_(od), access_(access), node_(node), timeout_ns_(static_cast<std::int64_t>(timeout_s * 1e9)) {}

can::CanFrame SdoServer::reply(std::uint8_t command, std::uint16_t index, std::uint8_t sub) const noexcept {
  can::CanFrame f;
  f.id = canopen::cob::sdo_response(node_);
  f.dlc = 8;
  f.data[0] = command;
  put_le(&f.data[1], index, 2);
  f.data[3] = sub;
  return f;
}

void SdoServer::begin(Phase phase, const ObjectEntry* entry, std::uint16_t index, std::uint8_t sub,
                      std::size_t size, bool size_indicated, std::int64_t now_ns) noexcept {
  phase_ = phase;
  entry_ = entry;
  index_ = index;
  sub_ = sub;
  toggle_ = 0;
  size_ = size;
  size_indicated_ = size_indicated;
  done_ = 0;
  last_ns_ = now_ns;
}

bool SdoServer::abort(std::uint16_t index, std::uint8_t sub, SdoAbort code,
                      can::CanFrame& response) noexcept {
  phase_ = Phase::kIdle;
  response = sdo_abort_frame(node_, index, sub, code);
  return true;
}

const ObjectEntry* SdoServer::resolve(std::uint16_t index, std::uint8_t sub, bool write,
                                      SdoAbort& refusal) const noexcept {
  if (const auto forced = access_.intercept(index, sub)) {
    refusal = *forced;
    return nullptr;
  }
  const ObjectEntry* entry = od_.find(index, sub);
  if (entry == nullptr) {
    refusal = od_.has_index(index) ? SdoAbort::kSubIndexDoesNotExist : SdoAbort::kObjectDoesNotExist;
    return nullptr;
  }
  if (write && entry->access == Access::kRo) {
    refusal = SdoAbort::kWriteOfReadOnly;
    return nullptr;
  }
  if (!write && entry->access == Access::kWo) {
    refusal = SdoAbort::kReadOfWriteOnly;
    return nullptr;
  }
  return entry;
}

bool SdoServer::handle(const can::CanFrame& request, std::int64_t now_ns, can::CanFrame& response) noexcept {
  if (request.kind != can::FrameKind::kData || request.dlc != 8) return false;
  switch (request.data[0] & sdo::kSpecifierMask) {
    case sdo::kClientInitiateDownload:
      return initiate_download(request, now_ns, response);
    case sdo::kClientDownloadSegment:
      return download_segment(request, now_ns, response);
    case sdo::kClientInitiateUpload:
      return initiate_upload(request, now_ns, response);
    case sdo::kClientUploadSegment:
      return upload_segment(request, now_ns, response);
    case sdo::kAbort:
      phase_ = Phase::kIdle;  // the client gave up: no answer (CiA 301 §7.2.4.3.17)
      return false;
    default:  // block download/upload (ccs 6, 5) and ccs 7
      return abort(request_index(request), request.data[3], SdoAbort::kInvalidCommandSpecifier, response);
  }
}

bool SdoServer::initiate_download(const can::CanFrame& request, std::int64_t now_ns,
                                  can::CanFrame& response) noexcept {
  phase_ = Phase::kIdle;  // a new initiate ends any transfer in progress
  const std::uint16_t index = request_index(request);
  const std::uint8_t sub = request.data[3];
  const std::uint8_t command = request.data[0];
  SdoAbort refusal{};
  const ObjectEntry* entry = resolve(index, sub, true, refusal);
  if (entry == nullptr) return abort(index, sub, refusal, response);
  const bool size_indicated = (command & sdo::kSizeIndicated) != 0;

  if ((command & sdo::kExpedited) != 0) {
    // Without a size, the four data bytes are the object's (CiA 301: "unspecified").
    std::size_t n = size_indicated ? 4U - sdo::expedited_unused(command) : 4U;
    if (!size_indicated && !entry->variable()) n = std::min<std::size_t>(n, entry->size);
    if (!entry->variable()) {
      if (n > entry->size) return abort(index, sub, SdoAbort::kLengthTooHigh, response);
      if (n < entry->size) return abort(index, sub, SdoAbort::kLengthTooLow, response);
    } else if (n > entry->capacity) {
      return abort(index, sub, SdoAbort::kLengthTooHigh, response);
    }
    if (const auto refused = access_.write(*entry, std::span(&request.data[4], n))) {
      return abort(index, sub, *refused, response);
    }
    response = reply(sdo::kServerInitiateDownload, index, sub);
    return true;
  }

  const std::size_t size = size_indicated ? get_le(&request.data[4], 4) : 0;
  if (size_indicated) {
    const std::size_t limit = entry->variable() ? entry->capacity : entry->size;
    if (size > limit) return abort(index, sub, SdoAbort::kLengthTooHigh, response);
    if (!entry->variable() && size < entry->size) return abort(index, sub, SdoAbort::kLengthTooLow, response);
  }
  begin(Phase::kDownload, entry, index, sub, size, size_indicated, now_ns);
  response = reply(sdo::kServerInitiateDownload, index, sub);
  return true;
}

bool SdoServer::download_segment(const can::CanFrame& request, std::int64_t now_ns,
                                 can::CanFrame& response) noexcept {
  if (phase_ != Phase::kDownload) return abort(0, 0, SdoAbort::kInvalidCommandSpecifier, response);
  const std::uint8_t command = request.data[0];
  const std::uint8_t toggle = command & sdo::kToggle;
  if (toggle != toggle_) return abort(index_, sub_, SdoAbort::kToggleBitNotAlternated, response);
  const std::size_t n = 7U - sdo::segment_unused(command);
  const std::size_t limit = entry_->variable() ? entry_->capacity : entry_->size;
  if (done_ + n > limit || (size_indicated_ && done_ + n > size_)) {
    return abort(index_, sub_, SdoAbort::kLengthTooHigh, response);
  }
  std::memcpy(&buffer_[done_], &request.data[1], n);
  done_ += n;
  toggle_ ^= sdo::kToggle;
  last_ns_ = now_ns;
  if ((command & sdo::kLastSegment) != 0) {
    if (size_indicated_ && done_ != size_) return abort(index_, sub_, SdoAbort::kLengthMismatch, response);
    if (!entry_->variable() && done_ < entry_->size)
      return abort(index_, sub_, SdoAbort::kLengthTooLow, response);
    phase_ = Phase::kIdle;
    if (const auto refused = access_.write(*entry_, std::span(buffer_.data(), done_))) {
      return abort(index_, sub_, *refused, response);
    }
  }
  response = reply(static_cast<std::uint8_t>(sdo::kServerDownloadSegment | toggle), 0, 0);
  return true;
}

bool SdoServer::initiate_upload(const can::CanFrame& request, std::int64_t now_ns,
                                can::CanFrame& response) noexcept {
  phase_ = Phase::kIdle;
  const std::uint16_t index = request_index(request);
  const std::uint8_t sub = request.data[3];
  SdoAbort refusal{};
  const ObjectEntry* entry = resolve(index, sub, false, refusal);
  if (entry == nullptr) return abort(index, sub, refusal, response);
  // The value is taken now: the segments carry one consistent copy.
  const std::size_t n = ObjectDictionary::read(*entry, buffer_);
  if (n > 0 && n <= 4) {
    response = reply(static_cast<std::uint8_t>(sdo::kServerInitiateUpload | ((4U - n) << 2) |
                                               sdo::kExpedited | sdo::kSizeIndicated),
                     index, sub);
    std::memcpy(&response.data[4], buffer_.data(), n);
    return true;
  }
  begin(Phase::kUpload, entry, index, sub, n, true, now_ns);
  response = reply(sdo::kServerInitiateUpload | sdo::kSizeIndicated, index, sub);
  put_le(&response.data[4], n, 4);
  return true;
}

bool SdoServer::upload_segment(const can::CanFrame& request, std::int64_t now_ns,
                               can::CanFrame& response) noexcept {
  if (phase_ != Phase::kUpload) return abort(0, 0, SdoAbort::kInvalidCommandSpecifier, response);
  const std::uint8_t toggle = request.data[0] & sdo::kToggle;
  if (toggle != toggle_) return abort(index_, sub_, SdoAbort::kToggleBitNotAlternated, response);
  const std::size_t n = std::min<std::size_t>(7, size_ - done_);
  const bool last = done_ + n == size_;
  response = reply(static_cast<std::uint8_t>(sdo::kServerUploadSegment | toggle | ((7U - n) << 1) |
                                             (last ? sdo::kLastSegment : 0U)),
                   0, 0);
  std::memcpy(&response.data[1], &buffer_[done_], n);
  done_ += n;
  toggle_ ^= sdo::kToggle;
  last_ns_ = now_ns;
  if (last) phase_ = Phase::kIdle;
  return true;
}

bool SdoServer::poll(std::int64_t now_ns, can::CanFrame& response) noexcept {
  if (phase_ == Phase::kIdle || now_ns - last_ns_ <= timeout_ns_) return false;
  return abort(index_, sub_, SdoAbort::kTimedOut, response);
}

}  // namespace softgrasp::canopen_sim
