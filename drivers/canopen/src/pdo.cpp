#include "softgrasp/canopen/pdo.hpp"

#include <string>

#include "little_endian.hpp"
#include "softgrasp/canopen/sdo_session.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::canopen {

void configure_pdo(SdoSession& session, const PdoConfig& config) {
  const bool rx = config.direction == PdoDirection::kReceive;
  const std::string name = std::string(rx ? "RPDO" : "TPDO") + std::to_string(config.number);
  const std::string subject = "CANopen node " + std::to_string(session.node()) + ": " + name;
  if (config.number < 1 || config.number > 4) {
    throw core::InputError(subject + ": PDO number expected in 1..4");
  }
  if (config.entries.empty() || config.entries.size() > 8) {
    throw core::InputError(subject + ": " + std::to_string(config.entries.size()) +
                           " mapped objects, expected 1..8");
  }
  unsigned bits = 0;
  for (const PdoEntry& entry : config.entries) bits += entry.bits;
  if (bits > 64) {
    throw core::InputError(subject + ": " + std::to_string(bits) + " bits mapped, a CAN frame holds 64");
  }
  if ((config.cob_id & ~can::CanFrame::kStandardIdMask) != 0) {
    throw core::InputError(subject + ": COB-ID " + std::to_string(config.cob_id) +
                           " is not an 11-bit identifier");
  }
  const auto offset = static_cast<std::uint16_t>(config.number - 1);
  const auto communication =
      static_cast<std::uint16_t>((rx ? od::kRpdoCommunicationBase : od::kTpdoCommunicationBase) + offset);
  const auto mapping =
      static_cast<std::uint16_t>((rx ? od::kRpdoMappingBase : od::kTpdoMappingBase) + offset);

  session.write_u32(communication, 1, config.cob_id | cob::kPdoInvalid);
  session.write_u8(mapping, 0, 0);
  std::uint8_t sub = 1;
  for (const PdoEntry& entry : config.entries) session.write_u32(mapping, sub++, mapping_value(entry));
  session.write_u8(mapping, 0, static_cast<std::uint8_t>(config.entries.size()));
  session.write_u8(communication, 2, config.transmission_type);
  session.write_u32(communication, 1, config.cob_id);
}

void configure_arm_pdos(SdoSession& session) {
  const NodeId node = session.node();
  configure_pdo(session,
                {PdoDirection::kReceive, 1, cob::rpdo(1, node), od::kTransmissionSyncEvery, arm_pdo::kRpdo1});
  configure_pdo(
      session, {PdoDirection::kTransmit, 1, cob::tpdo(1, node), od::kTransmissionSyncEvery, arm_pdo::kTpdo1});
  configure_pdo(
      session, {PdoDirection::kTransmit, 2, cob::tpdo(2, node), od::kTransmissionSyncEvery, arm_pdo::kTpdo2});
}

can::CanFrame encode_rpdo1(NodeId node, const ArmCommand& command) noexcept {
  can::CanFrame frame;
  frame.id = cob::rpdo(1, node);
  frame.dlc = 6;
  detail::store_le(&frame.data[0], command.controlword, 2);
  detail::store_le(&frame.data[2], static_cast<std::uint32_t>(command.target_position), 4);
  return frame;
}

bool decode_tpdo1(const can::CanFrame& frame, ArmFeedback& out) noexcept {
  if (frame.kind != can::FrameKind::kData || frame.dlc < 6) return false;
  out.statusword = static_cast<std::uint16_t>(detail::load_le(&frame.data[0], 2));
  out.position_actual = static_cast<std::int32_t>(detail::load_le(&frame.data[2], 4));
  return true;
}

bool decode_tpdo2(const can::CanFrame& frame, ArmFeedback& out) noexcept {
  if (frame.kind != can::FrameKind::kData || frame.dlc < 4) return false;
  out.velocity_actual = static_cast<std::int32_t>(detail::load_le(&frame.data[0], 4));
  return true;
}

}  // namespace softgrasp::canopen
