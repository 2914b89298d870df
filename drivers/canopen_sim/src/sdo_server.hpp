#pragma once
// The drive's SDO server (CiA 301 §7.2.4): expedited and segmented upload
// and download over one object dictionary, with the size, access and toggle
// checks and their abort codes. Block transfer is not offered: its command
// specifiers are answered with 0x05040001. Requests shorter than 8 bytes are
// not SDO frames (CiA 301 fixes the length) and are ignored.
//
// Pure protocol: a request frame in, at most one response frame out; the
// device validates and applies writes through SdoObjectAccess. Nothing
// allocates.

#include <array>
#include <cstdint>
#include <optional>
#include <span>

#include "object_dictionary.hpp"
#include "softgrasp/can/can_frame.hpp"
#include "softgrasp/canopen/protocol.hpp"

namespace softgrasp::canopen_sim {

/// What the SDO server asks the device.
class SdoObjectAccess {
 public:
  virtual ~SdoObjectAccess() = default;
  /// An abort the device forces on this object (fault injection), checked first.
  [[nodiscard]] virtual std::optional<canopen::SdoAbort> intercept(std::uint16_t index,
                                                                   std::uint8_t sub) noexcept = 0;
  /// Validates and stores a value whose existence, access and size the server checked.
  [[nodiscard]] virtual std::optional<canopen::SdoAbort> write(
      const ObjectEntry& entry, std::span<const std::uint8_t> bytes) noexcept = 0;
};

class SdoServer {
 public:
  SdoServer(const ObjectDictionary& od, SdoObjectAccess& access, canopen::NodeId node,
            double timeout_s) noexcept;

  /// Handles one request (COB-ID 0x600 + node); true with `response` set if the server answers.
  bool handle(const can::CanFrame& request, std::int64_t now_ns, can::CanFrame& response) noexcept;
  /// Aborts (0x05040000) a segmented transfer that has waited longer than the time-out.
  bool poll(std::int64_t now_ns, can::CanFrame& response) noexcept;
  /// Drops any transfer in progress (NMT reset).
  void reset() noexcept { phase_ = Phase::kIdle; }

 private:
  enum class Phase : std::uint8_t { kIdle, kDownload, kUpload };

  bool initiate_download(const can::CanFrame& request, std::int64_t now_ns, can::CanFrame& response) noexcept;
  bool download_segment(const can::CanFrame& request, std::int64_t now_ns, can::CanFrame& response) noexcept;
  bool initiate_upload(const can::CanFrame& request, std::int64_t now_ns, can::CanFrame& response) noexcept;
  bool upload_segment(const can::CanFrame& request, std::int64_t now_ns, can::CanFrame& response) noexcept;
  /// The entry for an access, or the abort that refuses it.
  const ObjectEntry* resolve(std::uint16_t index, std::uint8_t sub, bool write,
                             canopen::SdoAbort& refusal) const noexcept;
  bool abort(std::uint16_t index, std::uint8_t sub, canopen::SdoAbort code, can::CanFrame& response) noexcept;
  /// A response: the command byte, then the multiplexer (0 for segments, whose bytes 1..7 are data).
  [[nodiscard]] can::CanFrame reply(std::uint8_t command, std::uint16_t index,
                                    std::uint8_t sub) const noexcept;
  void begin(Phase phase, const ObjectEntry* entry, std::uint16_t index, std::uint8_t sub, std::size_t size,
             bool size_indicated, std::int64_t now_ns) noexcept;

  const ObjectDictionary& od_;
  SdoObjectAccess& access_;
  canopen::NodeId node_;
  std::int64_t timeout_ns_;

  Phase phase_ = Phase::kIdle;
  const ObjectEntry* entry_ = nullptr;
  std::uint16_t index_ = 0;
  std::uint8_t sub_ = 0;
  std::uint8_t toggle_ = 0;
  std::size_t size_ = 0;  ///< download: bytes announced (0 = not indicated); upload: bytes to send
  bool size_indicated_ = false;
  std::size_t done_ = 0;  ///< bytes received / sent
  std::int64_t last_ns_ = 0;
  std::array<std::uint8_t, ObjectDictionary::kMaxValueBytes> buffer_{};
};

/// An SDO abort frame from server `node` (CiA 301 §7.2.4.3.17).
[[nodiscard]] can::CanFrame sdo_abort_frame(canopen::NodeId node, std::uint16_t index, std::uint8_t sub,
                                            canopen::SdoAbort code) noexcept;

}  // namespace softgrasp::canopen_sim
