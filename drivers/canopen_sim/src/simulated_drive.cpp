#include "softgrasp/canopen_sim/simulated_drive.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "motion.hpp"
#include "object_dictionary.hpp"
#include "sdo_server.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::canopen_sim {

using canopen::DriveState;
using canopen::NmtState;
using canopen::SdoAbort;
namespace od = canopen::od;
namespace sw = canopen::sw;
namespace cob = canopen::cob;

namespace {

constexpr int kPdoCount = 2;
constexpr std::uint8_t kMaxMapped = 8;
constexpr std::uint16_t kTestDomain = 0x2000;     ///< RW domain for segmented download tests
constexpr std::uint16_t kTestWriteOnly = 0x2001;  ///< WO UNSIGNED32 (reads abort 0x06010001)
constexpr std::uint16_t kDeviceName = 0x1008;
constexpr std::uint32_t kFollowingErrorOff = 0xFFFFFFFFU;

struct PdoCommunication {
  std::uint8_t highest_sub = 2;
  std::uint32_t cob_id = 0;
  std::uint8_t transmission_type = 0xFF;
  std::uint16_t inhibit_time = 0;  ///< TPDO sub 3 [100 us]; stored, not applied
  std::uint16_t event_timer = 0;   ///< TPDO sub 5 [ms]; stored, not applied
  [[nodiscard]] bool valid() const noexcept { return (cob_id & cob::kPdoInvalid) == 0; }
};

struct PdoMapping {
  std::uint8_t count = 0;
  std::array<std::uint32_t, kMaxMapped> entries{};
};

/// CiA 402 table 30: the command in bits 0-3 (bit 7 is the fault reset edge).
enum class Command : std::uint8_t { kDisableVoltage, kQuickStop, kShutdown, kSwitchOn, kEnableOperation };

Command decode(std::uint16_t cw) noexcept {
  if ((cw & 0x02U) == 0) return Command::kDisableVoltage;
  if ((cw & 0x04U) == 0) return Command::kQuickStop;
  if ((cw & 0x01U) == 0) return Command::kShutdown;
  if ((cw & 0x08U) == 0) return Command::kSwitchOn;
  return Command::kEnableOperation;
}

/// COB-IDs a PDO may not use (CiA 301 §7.3.5, table 72: NMT, SYNC/EMCY,
/// TIME, SDO, NMT error control, LSS).
bool restricted_cob_id(std::uint32_t id) noexcept {
  return id <= 0x7F || (id >= 0x101 && id <= 0x180) || (id >= 0x581 && id <= 0x5FF) ||
         (id >= 0x601 && id <= 0x67F) || (id >= 0x6E0 && id <= 0x6FF) || id >= 0x701;
}

std::int32_t saturate_i32(double value) noexcept {
  constexpr double kMax = std::numeric_limits<std::int32_t>::max();
  constexpr double kMin = std::numeric_limits<std::int32_t>::min();
  return static_cast<std::int32_t>(std::llround(std::clamp(value, kMin, kMax)));
}

void require(bool ok, const std::string& field, const std::string& expected) {
  if (!ok) throw core::InputError("simulated drive config: " + field + ": expected " + expected);
}

}  // namespace

struct SimulatedDrive::Impl final : SdoObjectAccess {
  explicit Impl(const DriveConfig& config);

  // --- SdoObjectAccess
  std::optional<SdoAbort> intercept(std::uint16_t index, std::uint8_t sub) noexcept override;
  std::optional<SdoAbort> write(const ObjectEntry& entry,
                                std::span<const std::uint8_t> bytes) noexcept override;

  void on_frame(const can::CanFrame& frame, can::Transmitter& tx) noexcept;
  void on_time(can::Transmitter& tx) noexcept;

  // Setup.
  void build_dictionary();
  void reset_application() noexcept;
  void reset_communication() noexcept;

  // Per frame / per time step.
  bool take_injections(can::Transmitter& tx) noexcept;
  void advance(std::int64_t now_ns, can::Transmitter& tx) noexcept;
  void boot(can::Transmitter& tx) noexcept;
  void send(can::Transmitter& tx, const can::CanFrame& frame) noexcept;
  void handle_nmt(const can::CanFrame& frame, can::Transmitter& tx) noexcept;
  void handle_sync(can::Transmitter& tx) noexcept;
  void handle_rpdo(int n, const can::CanFrame& frame) noexcept;
  void apply_rpdo(int n, const std::uint8_t* data, std::size_t length) noexcept;
  std::size_t compose_tpdo(int n, std::uint8_t* data) noexcept;
  void send_tpdo(int n, can::Transmitter& tx) noexcept;
  void send_event_tpdos(can::Transmitter& tx) noexcept;
  void emcy(std::uint16_t code, can::Transmitter& tx) noexcept;

  // PDO rules.
  std::optional<SdoAbort> write_pdo_communication(PdoCommunication& comm, bool transmit, std::uint8_t sub,
                                                  std::uint64_t value) noexcept;
  std::optional<SdoAbort> write_pdo_mapping(PdoMapping& map, const PdoCommunication& comm, bool transmit,
                                            std::uint8_t sub, std::uint32_t value) noexcept;
  [[nodiscard]] std::optional<SdoAbort> check_mapping_word(std::uint32_t word, bool transmit) const noexcept;

  // CiA 402.
  void apply_controlword(std::uint16_t cw) noexcept;
  void enter(DriveState state) noexcept;
  void enter_fault(std::uint16_t code, std::uint8_t error_register) noexcept;
  void fault_reset() noexcept;
  void start_quick_stop() noexcept;
  void integrate(double dt) noexcept;
  void refresh() noexcept;
  [[nodiscard]] std::uint16_t statusword() const noexcept;
  [[nodiscard]] MotorStops stops() const noexcept;
  [[nodiscard]] bool following_error_exceeded() const noexcept;
  [[nodiscard]] double quick_stop_deceleration() const noexcept;
  /// Controlword bit 8 (halt).
  [[nodiscard]] bool halted() const noexcept { return (controlword_ & 0x0100U) != 0; }

  DriveConfig config_;
  MotorLimits limits_;
  double hard_lower_ = 0.0;  ///< [counts]
  double hard_upper_ = 0.0;
  ObjectDictionary od_;
  SdoServer sdo_;

  // --- Object values (the dictionary points here).
  std::uint32_t device_type_ = 0;
  std::uint8_t error_register_ = 0;
  std::array<std::uint8_t, ObjectDictionary::kMaxValueBytes> device_name_{};
  std::size_t device_name_length_ = 0;
  std::uint16_t heartbeat_ms_ = 0;
  std::uint8_t identity_count_ = 4;
  std::uint32_t vendor_id_ = 0, product_code_ = 0, revision_ = 0, serial_number_ = 0;
  std::array<PdoCommunication, kPdoCount> rpdo_comm_{}, tpdo_comm_{};
  std::array<PdoMapping, kPdoCount> rpdo_map_{}, tpdo_map_{};
  std::uint16_t error_code_ = 0;
  std::uint16_t controlword_ = 0;
  std::uint16_t statusword_ = 0;
  std::int16_t quick_stop_option_ = 2;
  std::int8_t mode_ = 0;
  std::int8_t mode_display_ = 0;
  std::int32_t position_actual_ = 0;
  std::uint32_t following_error_window_ = 0;
  std::uint16_t following_error_timeout_ = 0;
  std::int32_t velocity_actual_ = 0;
  std::int32_t target_position_ = 0;
  std::uint32_t profile_velocity_ = 0;
  std::uint32_t profile_acceleration_ = 0;
  std::uint32_t quick_stop_decel_ = 0;
  std::uint8_t two_ = 2;  ///< sub 0 of the 0x608F/0x6091/0x6092 records
  std::uint32_t encoder_increments_ = 0, encoder_revolutions_ = 1;
  std::uint32_t gear_motor_ = 1, gear_shaft_ = 1;
  std::uint32_t feed_ = 1, feed_revolutions_ = 1;
  std::int32_t following_error_actual_ = 0;
  std::int16_t current_actual_ = 0;
  std::array<std::uint8_t, ObjectDictionary::kMaxValueBytes> test_domain_{};
  std::size_t test_domain_length_ = 0;
  std::uint32_t test_write_only_ = 0;

  // --- Communication state.
  /// The bus's transmitter during on_frame/on_time (null outside them).
  can::Transmitter* tx_ = nullptr;
  bool powered_ = false;
  bool boot_pending_ = false;
  bool time_known_ = false;
  NmtState nmt_ = NmtState::kBootUp;
  std::int64_t now_ns_ = 0;  ///< bus time the model has been integrated to
  std::int64_t next_heartbeat_ns_ = 0;
  struct RpdoBuffer {
    bool pending = false;
    std::uint8_t length = 0;
    std::array<std::uint8_t, 8> data{};
  };
  std::array<RpdoBuffer, kPdoCount> rpdo_rx_{};
  std::array<std::uint8_t, kPdoCount> tpdo_sync_count_{};
  struct TpdoSent {
    bool valid = false;
    std::uint8_t length = 0;
    std::array<std::uint8_t, 8> data{};
    std::int64_t time_ns = 0;
  };
  std::array<TpdoSent, kPdoCount> tpdo_last_{};

  // --- Drive state.
  DriveState state_ = DriveState::kNotReadyToSwitchOn;
  std::uint16_t last_controlword_ = 0;
  bool fault_cause_ = false;  ///< the cause of the fault is still present
  std::uint16_t cause_code_ = 0;
  std::uint8_t cause_register_ = 0;
  bool ramping_ = false;  ///< quick stop / fault reaction: braking to rest
  Motor motor_;
  ProfileGenerator profile_;
  double demand_ = 0.0;           ///< position demand value [counts]
  double demand_velocity_ = 0.0;  ///< how fast the demand moves [counts/s]
  std::int64_t last_sync_ns_ = 0;
  /// While an RPDO is written: the controlword acts after all of its objects (target first).
  bool defer_controlword_ = false;
  bool setpoint_acknowledged_ = false;
  /// PP: a set-point taken while a move runs without "change set immediately" (one deep).
  bool buffered_ = false;
  double buffered_target_ = 0.0;       ///< [counts]
  double following_error_time_ = 0.0;  ///< [s] the window has been exceeded for

  // --- Fault injection (written from any thread).
  std::atomic<std::uint32_t> pending_fault_{0};  ///< 1<<31 | persistent<<30 | register<<16 | code
  std::atomic<bool> clear_cause_{false};
  std::atomic<Silence> silence_{Silence::kNone};
  std::atomic<bool> never_boot_{false};
  std::atomic<bool> blocked_{false};
  std::atomic<bool> drop_tpdos_{false};
  std::atomic<std::uint32_t> sdo_abort_{0};  ///< the index every SDO access to is aborted; 0 = none
  std::atomic<std::uint32_t> sdo_abort_code_{0};
  std::atomic<double> obstacle_{std::numeric_limits<double>::quiet_NaN()};
};

SimulatedDrive::Impl::Impl(const DriveConfig& config)
    : config_(config), sdo_(od_, *this, config.node_id, config.sdo_timeout) {
  require(config.node_id >= 1 && config.node_id <= canopen::kMaxNodeId, "node_id", "1..127");
  require(config.counts_per_unit > 0.0, "counts_per_unit", "> 0");
  require(config.max_velocity > 0.0, "max_velocity", "> 0");
  require(config.max_acceleration > 0.0, "max_acceleration", "> 0");
  require(config.lag_time_constant >= 0.0, "lag_time_constant", ">= 0 s");
  require(config.integration_step > 0.0 && config.integration_step <= 0.01, "integration_step",
          "in (0, 0.01] s");
  require(config.sdo_timeout > 0.0, "sdo_timeout", "> 0 s");
  require(config.device_name.size() <= ObjectDictionary::kMaxValueBytes, "device_name", "at most 64 bytes");
  limits_ = MotorLimits{config.max_velocity * config.counts_per_unit,
                        config.max_acceleration * config.counts_per_unit, config.lag_time_constant};
  require(config.lower_stop < config.upper_stop, "lower_stop, upper_stop", "lower_stop < upper_stop");
  require(config.initial_position >= config.lower_stop && config.initial_position <= config.upper_stop,
          "initial_position", "between lower_stop and upper_stop");
  hard_lower_ = config.lower_stop * config.counts_per_unit;
  hard_upper_ = config.upper_stop * config.counts_per_unit;
  std::copy(config.device_name.begin(), config.device_name.end(), device_name_.begin());
  device_name_length_ = config.device_name.size();
  motor_.place(config.initial_position * config.counts_per_unit);
  build_dictionary();
  never_boot_ = config.faults.never_boot;
  silence_ = config.faults.silence;
  blocked_ = config.faults.blocked;
  drop_tpdos_ = config.faults.drop_tpdos;
  sdo_abort_ = config.faults.sdo_abort_index;
  sdo_abort_code_ = config.faults.sdo_abort_code;
  reset_application();
  reset_communication();
}

void SimulatedDrive::Impl::build_dictionary() {
  using enum Access;
  od_.add(od::kDeviceType, 0, kRo, device_type_);
  od_.add(od::kErrorRegister, 0, kRo, error_register_, Mappable::kTpdo);
  od_.add_variable(kDeviceName, 0, kRo, std::span(device_name_.data(), device_name_length_),
                   device_name_length_);
  od_.add(od::kProducerHeartbeatTime, 0, kRw, heartbeat_ms_);
  od_.add(od::kIdentity, 0, kRo, identity_count_);
  od_.add(od::kIdentity, 1, kRo, vendor_id_);
  od_.add(od::kIdentity, 2, kRo, product_code_);
  od_.add(od::kIdentity, 3, kRo, revision_);
  od_.add(od::kIdentity, 4, kRo, serial_number_);
  for (int n = 0; n < kPdoCount; ++n) {
    const auto rc = static_cast<std::uint16_t>(od::kRpdoCommunicationBase + n);
    od_.add(rc, 0, kRo, rpdo_comm_[n].highest_sub);
    od_.add(rc, 1, kRw, rpdo_comm_[n].cob_id);
    od_.add(rc, 2, kRw, rpdo_comm_[n].transmission_type);
    const auto tc = static_cast<std::uint16_t>(od::kTpdoCommunicationBase + n);
    od_.add(tc, 0, kRo, tpdo_comm_[n].highest_sub);
    od_.add(tc, 1, kRw, tpdo_comm_[n].cob_id);
    od_.add(tc, 2, kRw, tpdo_comm_[n].transmission_type);
    od_.add(tc, 3, kRw, tpdo_comm_[n].inhibit_time);
    od_.add(tc, 5, kRw, tpdo_comm_[n].event_timer);
    const auto rm = static_cast<std::uint16_t>(od::kRpdoMappingBase + n);
    const auto tm = static_cast<std::uint16_t>(od::kTpdoMappingBase + n);
    od_.add(rm, 0, kRw, rpdo_map_[n].count);
    od_.add(tm, 0, kRw, tpdo_map_[n].count);
    for (std::uint8_t k = 0; k < kMaxMapped; ++k) {
      od_.add(rm, static_cast<std::uint8_t>(k + 1), kRw, rpdo_map_[n].entries[k]);
      od_.add(tm, static_cast<std::uint8_t>(k + 1), kRw, tpdo_map_[n].entries[k]);
    }
  }
  od_.add(od::kErrorCode, 0, kRo, error_code_, Mappable::kTpdo);
  od_.add(od::kControlword, 0, kRw, controlword_, Mappable::kRpdo);
  od_.add(od::kStatusword, 0, kRo, statusword_, Mappable::kTpdo);
  od_.add(od::kQuickStopOptionCode, 0, kRw, quick_stop_option_);
  od_.add(od::kModesOfOperation, 0, kRw, mode_, Mappable::kRpdo);
  od_.add(od::kModesOfOperationDisplay, 0, kRo, mode_display_, Mappable::kTpdo);
  od_.add(od::kPositionActualValue, 0, kRo, position_actual_, Mappable::kTpdo);
  od_.add(od::kFollowingErrorWindow, 0, kRw, following_error_window_);
  od_.add(od::kFollowingErrorTimeOut, 0, kRw, following_error_timeout_);
  od_.add(od::kVelocityActualValue, 0, kRo, velocity_actual_, Mappable::kTpdo);
  od_.add(od::kTargetPosition, 0, kRw, target_position_, Mappable::kRpdo);
  od_.add(od::kProfileVelocity, 0, kRw, profile_velocity_, Mappable::kRpdo);
  od_.add(od::kProfileAcceleration, 0, kRw, profile_acceleration_, Mappable::kRpdo);
  od_.add(od::kQuickStopDeceleration, 0, kRw, quick_stop_decel_);
  od_.add(od::kPositionEncoderResolution, 0, kRo, two_);
  od_.add(od::kPositionEncoderResolution, 1, kRw, encoder_increments_);
  od_.add(od::kPositionEncoderResolution, 2, kRw, encoder_revolutions_);
  od_.add(od::kGearRatio, 0, kRo, two_);
  od_.add(od::kGearRatio, 1, kRw, gear_motor_);
  od_.add(od::kGearRatio, 2, kRw, gear_shaft_);
  od_.add(od::kFeedConstant, 0, kRo, two_);
  od_.add(od::kFeedConstant, 1, kRw, feed_);
  od_.add(od::kFeedConstant, 2, kRw, feed_revolutions_);
  od_.add(od::kFollowingErrorActualValue, 0, kRo, following_error_actual_, Mappable::kTpdo);
  od_.add(od::kCurrentActualValue, 0, kRo, current_actual_, Mappable::kTpdo);
  od_.add_variable(kTestDomain, 0, kRw, test_domain_, test_domain_length_);
  od_.add(kTestWriteOnly, 0, kWo, test_write_only_);
  od_.seal();
}

void SimulatedDrive::Impl::reset_application() noexcept {
  // CiA 402 objects to their defaults; the motor stays where it is.
  error_code_ = 0;
  error_register_ = 0;
  controlword_ = 0;
  last_controlword_ = 0;
  quick_stop_option_ = 2;
  mode_ = 0;
  mode_display_ = 0;
  following_error_window_ = config_.following_error_window;
  following_error_timeout_ = config_.following_error_timeout_ms;
  target_position_ = saturate_i32(motor_.position());
  profile_velocity_ = static_cast<std::uint32_t>(limits_.max_velocity / 2.0);
  profile_acceleration_ = static_cast<std::uint32_t>(limits_.max_acceleration / 2.0);
  quick_stop_decel_ = static_cast<std::uint32_t>(limits_.max_acceleration);
  // Counts per motor revolution as if the motor shaft turned one radian per unit.
  encoder_increments_ = static_cast<std::uint32_t>(std::llround(config_.counts_per_unit * 2.0 * M_PI));
  encoder_revolutions_ = 1;
  gear_motor_ = gear_shaft_ = feed_ = feed_revolutions_ = 1;
  test_domain_length_ = 0;
  state_ = DriveState::kNotReadyToSwitchOn;
  ramping_ = false;
  setpoint_acknowledged_ = false;
  buffered_ = false;
  following_error_time_ = 0.0;
  motor_.release();
  demand_ = motor_.position();
  demand_velocity_ = 0.0;
  profile_.reset(demand_);
  refresh();
}

void SimulatedDrive::Impl::reset_communication() noexcept {
  device_type_ = config_.device_type;
  vendor_id_ = config_.vendor_id;
  product_code_ = config_.product_code;
  revision_ = config_.revision;
  serial_number_ = config_.serial_number;
  heartbeat_ms_ = config_.heartbeat_ms;
  // CiA 402's predefined mapping for PDO 1 and 2, event-driven (type 255),
  // on the predefined connection set's COB-IDs.
  const auto node = config_.node_id;
  for (int n = 0; n < kPdoCount; ++n) {
    rpdo_comm_[n] = PdoCommunication{2, cob::rpdo(n + 1, node), 0xFF, 0, 0};
    tpdo_comm_[n] = PdoCommunication{5, cob::tpdo(n + 1, node), 0xFF, 0, 0};
    rpdo_map_[n] = PdoMapping{};
    tpdo_map_[n] = PdoMapping{};
    rpdo_rx_[n] = RpdoBuffer{};
    tpdo_last_[n] = TpdoSent{};
    tpdo_sync_count_[n] = 0;
  }
  const std::uint32_t cw = std::uint32_t{od::kControlword} << 16 | 16U;
  const std::uint32_t mode = std::uint32_t{od::kModesOfOperation} << 16 | 8U;
  const std::uint32_t status = std::uint32_t{od::kStatusword} << 16 | 16U;
  const std::uint32_t display = std::uint32_t{od::kModesOfOperationDisplay} << 16 | 8U;
  rpdo_map_[0] = PdoMapping{1, {cw}};
  rpdo_map_[1] = PdoMapping{2, {cw, mode}};
  tpdo_map_[0] = PdoMapping{1, {status}};
  tpdo_map_[1] = PdoMapping{2, {status, display}};
  sdo_.reset();
  nmt_ = NmtState::kBootUp;
  boot_pending_ = true;
}

// ---------------------------------------------------------------- frames

void SimulatedDrive::Impl::send(can::Transmitter& tx, const can::CanFrame& frame) noexcept {
  const Silence silence = silence_.load(std::memory_order_relaxed);
  if (silence == Silence::kAll) return;
  if (silence == Silence::kHeartbeat && frame.id == cob::heartbeat(config_.node_id)) return;
  tx.send(frame);
}

bool SimulatedDrive::Impl::take_injections(can::Transmitter& tx) noexcept {
  if (never_boot_.load(std::memory_order_relaxed)) {
    powered_ = false;
    return false;
  }
  if (!powered_) {
    // Power-on: the motor is where it was, everything else starts afresh.
    powered_ = true;
    time_known_ = false;
    reset_application();
    reset_communication();
  }
  if (!time_known_) {
    now_ns_ = tx.now_ns();
    time_known_ = true;
  }
  if (clear_cause_.exchange(false, std::memory_order_relaxed)) fault_cause_ = false;
  const std::uint32_t fault = pending_fault_.exchange(0, std::memory_order_relaxed);
  if (fault != 0) {
    if (boot_pending_) boot(tx);
    fault_cause_ = (fault & (1U << 30)) != 0;
    cause_code_ = static_cast<std::uint16_t>(fault & 0xFFFFU);
    cause_register_ = static_cast<std::uint8_t>(fault >> 16);
    enter_fault(cause_code_, cause_register_);
  }
  return true;
}

void SimulatedDrive::Impl::boot(can::Transmitter& tx) noexcept {
  boot_pending_ = false;
  nmt_ = NmtState::kPreOperational;
  send(tx, can::make_frame(cob::heartbeat(config_.node_id), {static_cast<std::uint8_t>(NmtState::kBootUp)}));
  next_heartbeat_ns_ = now_ns_ + std::int64_t{heartbeat_ms_} * 1'000'000;
  if (state_ == DriveState::kNotReadyToSwitchOn) enter(DriveState::kSwitchOnDisabled);  // transitions 0, 1
  if (fault_cause_) enter_fault(cause_code_, cause_register_);  // the cause outlives a reset
}

void SimulatedDrive::Impl::on_time(can::Transmitter& tx) noexcept {
  if (!take_injections(tx)) return;
  advance(tx.now_ns(), tx);
}

void SimulatedDrive::Impl::advance(std::int64_t now_ns, can::Transmitter& tx) noexcept {
  if (boot_pending_) boot(tx);
  if (now_ns > now_ns_) {
    const double total = static_cast<double>(now_ns - now_ns_) * 1e-9;
    // Whole steps plus the remainder; long gaps (a paused clock) take larger steps.
    const int steps =
        static_cast<int>(std::min(std::ceil(total / config_.integration_step - 1e-9), 100000.0));
    const double dt = total / std::max(steps, 1);
    for (int i = 0; i < steps; ++i) integrate(dt);
    now_ns_ = now_ns;
    refresh();
  }
  if (heartbeat_ms_ > 0 && now_ns_ >= next_heartbeat_ns_) {
    send(tx, can::make_frame(cob::heartbeat(config_.node_id), {static_cast<std::uint8_t>(nmt_)}));
    const std::int64_t period = std::int64_t{heartbeat_ms_} * 1'000'000;
    next_heartbeat_ns_ += period;
    if (next_heartbeat_ns_ <= now_ns_) next_heartbeat_ns_ = now_ns_ + period;  // no burst after a gap
  }
  can::CanFrame response;
  if (nmt_ != NmtState::kStopped && sdo_.poll(now_ns_, response)) send(tx, response);
  if (nmt_ == NmtState::kOperational) send_event_tpdos(tx);
}

void SimulatedDrive::Impl::on_frame(const can::CanFrame& frame, can::Transmitter& tx) noexcept {
  if (!take_injections(tx)) return;
  advance(tx.now_ns(), tx);
  if (frame.kind != can::FrameKind::kData || frame.extended) return;
  const canopen::NodeId node = config_.node_id;
  if (frame.id == cob::kNmt) {
    handle_nmt(frame, tx);
    return;
  }
  // Stopped: NMT and heartbeat only (CiA 301 §7.3.2.2.4.3).
  if (nmt_ == NmtState::kStopped) return;
  if (frame.id == cob::sdo_request(node)) {
    can::CanFrame response;
    if (sdo_.handle(frame, now_ns_, response)) send(tx, response);
    refresh();
    if (nmt_ == NmtState::kOperational) send_event_tpdos(tx);
    return;
  }
  if (nmt_ != NmtState::kOperational) return;
  if (frame.id == cob::kSync) {
    handle_sync(tx);
    return;
  }
  for (int n = 0; n < kPdoCount; ++n) {
    if (rpdo_comm_[n].valid() && frame.id == (rpdo_comm_[n].cob_id & can::CanFrame::kStandardIdMask)) {
      handle_rpdo(n, frame);
      send_event_tpdos(tx);
    }
  }
}

void SimulatedDrive::Impl::handle_nmt(const can::CanFrame& frame, can::Transmitter& tx) noexcept {
  if (frame.dlc < 2) return;
  if (frame.data[1] != 0 && frame.data[1] != config_.node_id) return;
  switch (static_cast<canopen::NmtCommand>(frame.data[0])) {
    case canopen::NmtCommand::kStart:
      if (nmt_ != NmtState::kOperational) {
        nmt_ = NmtState::kOperational;
        for (int n = 0; n < kPdoCount; ++n) {
          tpdo_sync_count_[n] = 0;
          tpdo_last_[n].valid = false;  // event-driven TPDOs go out once on entry
          rpdo_rx_[n].pending = false;
        }
        send_event_tpdos(tx);
      }
      break;
    case canopen::NmtCommand::kStop:
      nmt_ = NmtState::kStopped;
      sdo_.reset();
      break;
    case canopen::NmtCommand::kEnterPreOperational:
      nmt_ = NmtState::kPreOperational;
      break;
    case canopen::NmtCommand::kResetNode:
      reset_application();
      reset_communication();
      boot(tx);
      break;
    case canopen::NmtCommand::kResetCommunication:
      reset_communication();
      boot(tx);
      break;
  }
}

// ------------------------------------------------------------------ PDOs

void SimulatedDrive::Impl::handle_sync(can::Transmitter& tx) noexcept {
  // Inputs are sampled at the SYNC, then the set-points received in the
  // cycle before it are actuated (CiA 301 §7.3.3.2 synchronous transmission).
  for (int n = 0; n < kPdoCount; ++n) {
    const PdoCommunication& comm = tpdo_comm_[n];
    if (!comm.valid() || comm.transmission_type > 240) continue;
    if (comm.transmission_type == 0) {  // acyclic synchronous: at the SYNC, if the data changed
      std::array<std::uint8_t, 8> data{};
      const std::size_t length = compose_tpdo(n, data.data());
      if (!tpdo_last_[n].valid || length != tpdo_last_[n].length || data != tpdo_last_[n].data)
        send_tpdo(n, tx);
      continue;
    }
    if (++tpdo_sync_count_[n] >= comm.transmission_type) {
      tpdo_sync_count_[n] = 0;
      send_tpdo(n, tx);
    }
  }
  for (int n = 0; n < kPdoCount; ++n) {
    RpdoBuffer& rx = rpdo_rx_[n];
    if (!rx.pending) continue;
    rx.pending = false;
    apply_rpdo(n, rx.data.data(), rx.length);
  }
  // CSP: the set-point of this cycle is the last target received.
  if (state_ == DriveState::kOperationEnabled &&
      mode_display_ == static_cast<std::int8_t>(canopen::OperationMode::kCyclicSynchronousPosition)) {
    const double period = static_cast<double>(now_ns_ - last_sync_ns_) * 1e-9;
    demand_velocity_ = period > 0.0 ? (target_position_ - demand_) / period : 0.0;
    demand_ = target_position_;
  }
  last_sync_ns_ = now_ns_;
  refresh();
}

void SimulatedDrive::Impl::handle_rpdo(int n, const can::CanFrame& frame) noexcept {
  const std::uint8_t type = rpdo_comm_[n].transmission_type;
  if (type <= 240) {
    RpdoBuffer& rx = rpdo_rx_[n];
    rx.pending = true;
    rx.length = frame.dlc;
    rx.data = frame.data;
    return;
  }
  apply_rpdo(n, frame.data.data(), frame.dlc);
  refresh();
}

void SimulatedDrive::Impl::apply_rpdo(int n, const std::uint8_t* data, std::size_t length) noexcept {
  const PdoMapping& map = rpdo_map_[n];
  std::size_t needed = 0;
  for (std::uint8_t k = 0; k < map.count; ++k) needed += (map.entries[k] & 0xFFU) / 8U;
  // A PDO shorter than its mapping is not used (CiA 301 §7.3.3.4).
  if (length < needed) return;
  std::size_t offset = 0;
  bool controlword_written = false;
  defer_controlword_ = true;
  for (std::uint8_t k = 0; k < map.count; ++k) {
    const std::uint32_t word = map.entries[k];
    const std::size_t bytes = (word & 0xFFU) / 8U;
    const ObjectEntry* entry =
        od_.find(static_cast<std::uint16_t>(word >> 16), static_cast<std::uint8_t>((word >> 8) & 0xFFU));
    // A value the object refuses (a mode it does not offer) is dropped: a PDO has no answer.
    if (entry != nullptr) static_cast<void>(write(*entry, std::span(data + offset, bytes)));
    controlword_written = controlword_written || (entry != nullptr && entry->index == od::kControlword);
    offset += bytes;
  }
  defer_controlword_ = false;
  if (controlword_written) apply_controlword(controlword_);
}

std::size_t SimulatedDrive::Impl::compose_tpdo(int n, std::uint8_t* data) noexcept {
  const PdoMapping& map = tpdo_map_[n];
  std::size_t offset = 0;
  for (std::uint8_t k = 0; k < map.count; ++k) {
    const std::uint32_t word = map.entries[k];
    const ObjectEntry* entry =
        od_.find(static_cast<std::uint16_t>(word >> 16), static_cast<std::uint8_t>((word >> 8) & 0xFFU));
    const std::size_t bytes = (word & 0xFFU) / 8U;
    if (entry != nullptr && offset + bytes <= 8) {
      ObjectDictionary::read(*entry, std::span(data + offset, bytes));
    }
    offset += bytes;
  }
  return std::min<std::size_t>(offset, 8);
}

void SimulatedDrive::Impl::send_tpdo(int n, can::Transmitter& tx) noexcept {
  can::CanFrame frame;
  frame.id = tpdo_comm_[n].cob_id & can::CanFrame::kStandardIdMask;
  frame.dlc = static_cast<std::uint8_t>(compose_tpdo(n, frame.data.data()));
  tpdo_last_[n] = TpdoSent{true, frame.dlc, frame.data, now_ns_};
  if (drop_tpdos_.load(std::memory_order_relaxed)) return;
  send(tx, frame);
}

void SimulatedDrive::Impl::send_event_tpdos(can::Transmitter& tx) noexcept {
  for (int n = 0; n < kPdoCount; ++n) {
    const PdoCommunication& comm = tpdo_comm_[n];
    if (!comm.valid() || comm.transmission_type < 254) continue;
    std::array<std::uint8_t, 8> data{};
    const std::size_t length = compose_tpdo(n, data.data());
    const TpdoSent& last = tpdo_last_[n];
    const bool changed = !last.valid || length != last.length || data != last.data;
    const std::int64_t since = now_ns_ - last.time_ns;
    // The event timer [ms] sends unchanged data too; the inhibit time [100 us]
    // holds back a change that follows the last PDO too closely.
    const bool timer_due = comm.event_timer > 0 && since >= std::int64_t{comm.event_timer} * 1'000'000;
    const bool inhibited =
        last.valid && comm.inhibit_time > 0 && since < std::int64_t{comm.inhibit_time} * 100'000;
    if ((changed || timer_due) && !inhibited) send_tpdo(n, tx);
  }
}

void SimulatedDrive::Impl::emcy(std::uint16_t code, can::Transmitter& tx) noexcept {
  if (nmt_ != NmtState::kPreOperational && nmt_ != NmtState::kOperational) return;
  can::CanFrame frame;
  frame.id = cob::emcy(config_.node_id);
  frame.dlc = 8;
  put_le(frame.data.data(), code, 2);
  frame.data[2] = error_register_;
  send(tx, frame);
}

// ------------------------------------------------------------ SDO writes

std::optional<SdoAbort> SimulatedDrive::Impl::intercept(std::uint16_t index, std::uint8_t /*sub*/) noexcept {
  const std::uint32_t forced = sdo_abort_.load(std::memory_order_relaxed);
  if (forced != 0 && forced == index)
    return static_cast<SdoAbort>(sdo_abort_code_.load(std::memory_order_relaxed));
  return std::nullopt;
}

std::optional<SdoAbort> SimulatedDrive::Impl::write(const ObjectEntry& entry,
                                                    std::span<const std::uint8_t> bytes) noexcept {
  const std::uint64_t value = get_le(bytes.data(), std::min<std::size_t>(bytes.size(), 8));
  const std::uint16_t index = entry.index;
  if (index >= od::kRpdoCommunicationBase && index < od::kRpdoCommunicationBase + kPdoCount) {
    return write_pdo_communication(rpdo_comm_[index - od::kRpdoCommunicationBase], false, entry.sub, value);
  }
  if (index >= od::kTpdoCommunicationBase && index < od::kTpdoCommunicationBase + kPdoCount) {
    return write_pdo_communication(tpdo_comm_[index - od::kTpdoCommunicationBase], true, entry.sub, value);
  }
  if (index >= od::kRpdoMappingBase && index < od::kRpdoMappingBase + kPdoCount) {
    const int n = index - od::kRpdoMappingBase;
    return write_pdo_mapping(rpdo_map_[n], rpdo_comm_[n], false, entry.sub,
                             static_cast<std::uint32_t>(value));
  }
  if (index >= od::kTpdoMappingBase && index < od::kTpdoMappingBase + kPdoCount) {
    const int n = index - od::kTpdoMappingBase;
    return write_pdo_mapping(tpdo_map_[n], tpdo_comm_[n], true, entry.sub, static_cast<std::uint32_t>(value));
  }
  switch (index) {
    case od::kProducerHeartbeatTime:
      heartbeat_ms_ = static_cast<std::uint16_t>(value);
      next_heartbeat_ns_ = now_ns_ + std::int64_t{heartbeat_ms_} * 1'000'000;
      return std::nullopt;
    case od::kControlword:
      if (defer_controlword_) {
        controlword_ = static_cast<std::uint16_t>(value);
      } else {
        apply_controlword(static_cast<std::uint16_t>(value));
      }
      return std::nullopt;
    case od::kQuickStopOptionCode: {
      const auto option = static_cast<std::int16_t>(value);
      if (option < 0 || option > 8) return SdoAbort::kValueRangeExceeded;
      quick_stop_option_ = option;
      return std::nullopt;
    }
    case od::kModesOfOperation: {
      const auto mode = static_cast<std::int8_t>(value);
      if (mode != static_cast<std::int8_t>(canopen::OperationMode::kProfilePosition) &&
          mode != static_cast<std::int8_t>(canopen::OperationMode::kCyclicSynchronousPosition)) {
        return SdoAbort::kValueRangeExceeded;
      }
      if (mode != mode_display_) {
        // A mode change starts from where the motor is (no jump to an old set-point).
        demand_ = motor_.position();
        demand_velocity_ = 0.0;
        profile_.reset(demand_);
        setpoint_acknowledged_ = false;
        buffered_ = false;
      }
      mode_ = mode;
      mode_display_ = mode;
      return std::nullopt;
    }
    case od::kProfileAcceleration:
    case od::kQuickStopDeceleration:
    case od::kPositionEncoderResolution:
    case od::kGearRatio:
    case od::kFeedConstant:
      if (value == 0) return SdoAbort::kValueRangeExceeded;
      break;
    default:
      break;
  }
  ObjectDictionary::store(entry, bytes);
  return std::nullopt;
}

std::optional<SdoAbort> SimulatedDrive::Impl::write_pdo_communication(PdoCommunication& comm, bool transmit,
                                                                      std::uint8_t sub,
                                                                      std::uint64_t value) noexcept {
  if (sub == 1) {
    const auto cob_id = static_cast<std::uint32_t>(value);
    const bool becomes_valid = (cob_id & cob::kPdoInvalid) == 0;
    const std::uint32_t id = cob_id & can::CanFrame::kStandardIdMask;
    // 29-bit identifiers are not offered (bit 29); a valid PDO keeps its
    // identifier until it is made invalid (CiA 301 §7.5.2.35).
    if ((cob_id & 0x20000000U) != 0 || (cob_id & 0x1FFFF800U) != 0) return SdoAbort::kValueRangeExceeded;
    if (becomes_valid && restricted_cob_id(id)) return SdoAbort::kValueRangeExceeded;
    if (comm.valid() && becomes_valid && id != (comm.cob_id & can::CanFrame::kStandardIdMask)) {
      return SdoAbort::kValueRangeExceeded;
    }
    comm.cob_id = cob_id;
    return std::nullopt;
  }
  if (sub == 2) {
    const auto type = static_cast<std::uint8_t>(value);
    if (type > 240 && type < 254) return SdoAbort::kValueRangeExceeded;  // reserved, or RTR-only
    comm.transmission_type = type;
    return std::nullopt;
  }
  if (transmit && sub == 3) {
    if (comm.valid()) return SdoAbort::kUnsupportedAccess;  // inhibit time: only while invalid
    comm.inhibit_time = static_cast<std::uint16_t>(value);
    return std::nullopt;
  }
  if (transmit && sub == 5) {
    comm.event_timer = static_cast<std::uint16_t>(value);
    return std::nullopt;
  }
  return SdoAbort::kSubIndexDoesNotExist;
}

std::optional<SdoAbort> SimulatedDrive::Impl::check_mapping_word(std::uint32_t word,
                                                                 bool transmit) const noexcept {
  const ObjectEntry* entry =
      od_.find(static_cast<std::uint16_t>(word >> 16), static_cast<std::uint8_t>((word >> 8) & 0xFFU));
  if (entry == nullptr) return SdoAbort::kObjectDoesNotExist;
  if (entry->mappable != (transmit ? Mappable::kTpdo : Mappable::kRpdo)) return SdoAbort::kCannotBeMapped;
  if ((word & 0xFFU) != entry->size * 8U) return SdoAbort::kCannotBeMapped;  // only whole objects
  return std::nullopt;
}

std::optional<SdoAbort> SimulatedDrive::Impl::write_pdo_mapping(PdoMapping& map, const PdoCommunication& comm,
                                                                bool transmit, std::uint8_t sub,
                                                                std::uint32_t value) noexcept {
  // CiA 301 §7.5.2.36's procedure: make the PDO invalid, set sub 0 to 0,
  // write the entries, set sub 0 to their number, make the PDO valid.
  if (comm.valid()) return SdoAbort::kUnsupportedAccess;
  if (sub == 0) {
    if (value > kMaxMapped) return SdoAbort::kPdoLengthExceeded;
    std::uint32_t bits = 0;
    for (std::uint32_t k = 0; k < value; ++k) {
      if (const auto refused = check_mapping_word(map.entries[k], transmit)) {
        return refused == SdoAbort::kObjectDoesNotExist ? SdoAbort::kCannotBeMapped : *refused;
      }
      bits += map.entries[k] & 0xFFU;
    }
    if (bits > 64) return SdoAbort::kPdoLengthExceeded;
    map.count = static_cast<std::uint8_t>(value);
    return std::nullopt;
  }
  if (map.count != 0) return SdoAbort::kParameterIncompatibility;
  if (value != 0) {
    if (const auto refused = check_mapping_word(value, transmit)) return refused;
  }
  map.entries[sub - 1U] = value;
  return std::nullopt;
}

// --------------------------------------------------------------- CiA 402

void SimulatedDrive::Impl::enter(DriveState state) noexcept {
  const bool energized_before =
      state_ == DriveState::kOperationEnabled || state_ == DriveState::kQuickStopActive;
  state_ = state;
  if (state == DriveState::kOperationEnabled && !energized_before) {
    demand_ = motor_.position();
    demand_velocity_ = 0.0;
    profile_.reset(demand_);
    following_error_time_ = 0.0;
  }
  if (state != DriveState::kOperationEnabled && state != DriveState::kQuickStopActive &&
      state != DriveState::kFaultReactionActive) {
    motor_.release();  // no torque: the motor stays where it is
    demand_ = motor_.position();
    demand_velocity_ = 0.0;
    ramping_ = false;
  }
  setpoint_acknowledged_ = false;
  buffered_ = false;
  refresh();
}

double SimulatedDrive::Impl::quick_stop_deceleration() const noexcept {
  switch (quick_stop_option_) {
    case 1:
    case 5:
      return static_cast<double>(profile_acceleration_);  // the slow-down ramp
    case 2:
    case 6:
      return static_cast<double>(quick_stop_decel_);
    default:
      return limits_.max_acceleration;  // at the current limit
  }
}

void SimulatedDrive::Impl::start_quick_stop() noexcept {
  if (quick_stop_option_ == 0) {  // disable the drive function: no ramp
    enter(DriveState::kSwitchOnDisabled);
    return;
  }
  enter(DriveState::kQuickStopActive);
  ramping_ = true;
}

void SimulatedDrive::Impl::apply_controlword(std::uint16_t cw) noexcept {
  const bool reset_edge =
      (cw & canopen::cw::kFaultReset) != 0 && (last_controlword_ & canopen::cw::kFaultReset) == 0;
  const bool setpoint_edge =
      (cw & canopen::cw::kNewSetPoint) != 0 && (last_controlword_ & canopen::cw::kNewSetPoint) == 0;
  last_controlword_ = cw;
  controlword_ = cw;
  if (state_ == DriveState::kFault) {
    if (reset_edge && !fault_cause_) fault_reset();
    return;
  }
  if (state_ == DriveState::kFaultReactionActive) return;
  const Command command = decode(cw);
  switch (state_) {
    case DriveState::kNotReadyToSwitchOn:
    case DriveState::kFaultReactionActive:
    case DriveState::kFault:
      break;
    case DriveState::kSwitchOnDisabled:
      if (command == Command::kShutdown) enter(DriveState::kReadyToSwitchOn);  // 2
      break;
    case DriveState::kReadyToSwitchOn:
      if (command == Command::kSwitchOn) enter(DriveState::kSwitchedOn);  // 3
      if (command == Command::kEnableOperation) {                         // 3 then 4
        enter(DriveState::kSwitchedOn);
        enter(DriveState::kOperationEnabled);
      }
      if (command == Command::kDisableVoltage || command == Command::kQuickStop) {
        enter(DriveState::kSwitchOnDisabled);  // 7
      }
      break;
    case DriveState::kSwitchedOn:
      if (command == Command::kEnableOperation) enter(DriveState::kOperationEnabled);  // 4
      if (command == Command::kShutdown) enter(DriveState::kReadyToSwitchOn);          // 6
      if (command == Command::kDisableVoltage || command == Command::kQuickStop) {
        enter(DriveState::kSwitchOnDisabled);  // 10
      }
      break;
    case DriveState::kOperationEnabled:
      if (command == Command::kSwitchOn) enter(DriveState::kSwitchedOn);              // 5
      if (command == Command::kShutdown) enter(DriveState::kReadyToSwitchOn);         // 8
      if (command == Command::kDisableVoltage) enter(DriveState::kSwitchOnDisabled);  // 9
      if (command == Command::kQuickStop) start_quick_stop();                         // 11
      break;
    case DriveState::kQuickStopActive:
      if (command == Command::kDisableVoltage) enter(DriveState::kSwitchOnDisabled);  // 12
      if (command == Command::kEnableOperation && quick_stop_option_ >= 5) {          // 16
        ramping_ = false;
        state_ = DriveState::kOperationEnabled;
        demand_ = motor_.position();
        demand_velocity_ = 0.0;
        profile_.reset(demand_);
      }
      break;
  }
  // Profile position: bit 4's rising edge takes the target (bit 6: relative).
  const bool profile_position =
      mode_display_ == static_cast<std::int8_t>(canopen::OperationMode::kProfilePosition);
  if (state_ == DriveState::kOperationEnabled && profile_position) {
    // Bit 5 set, or no move running: the set-point replaces the current one
    // at once. Otherwise it waits until the running move has reached its
    // target (one set-point deep; with the buffer full an edge is not taken).
    if (setpoint_edge && (!buffered_ || !profile_.active())) {
      const bool relative = (cw & 0x0040U) != 0;
      const bool immediately = (cw & canopen::cw::kChangeSetImmediately) != 0;
      const double target = (relative ? profile_.target() : 0.0) + static_cast<double>(target_position_);
      if (immediately || !profile_.active()) {
        profile_.start(target);
        buffered_ = false;
      } else {
        buffered_target_ = target;
        buffered_ = true;
      }
      setpoint_acknowledged_ = true;
    }
    // Bit 12 falls with bit 4 unless a buffered set-point still fills the buffer.
    if ((cw & canopen::cw::kNewSetPoint) == 0) setpoint_acknowledged_ = buffered_;
  }
  refresh();
}

void SimulatedDrive::Impl::enter_fault(std::uint16_t code, std::uint8_t error_register) noexcept {
  if (state_ == DriveState::kFault || state_ == DriveState::kFaultReactionActive) return;
  const bool energized = state_ == DriveState::kOperationEnabled || state_ == DriveState::kQuickStopActive;
  error_code_ = code;
  error_register_ =
      static_cast<std::uint8_t>(error_register_ | error_register | canopen::error_register::kGeneric);
  state_ = DriveState::kFaultReactionActive;  // 13
  setpoint_acknowledged_ = false;
  buffered_ = false;
  if (tx_ != nullptr) emcy(code, *tx_);
  // Fault reaction: a moving, energized motor brakes on the quick stop ramp first.
  ramping_ = energized && motor_.velocity() != 0.0;
  if (!ramping_) enter(DriveState::kFault);  // 14
  refresh();
}

void SimulatedDrive::Impl::fault_reset() noexcept {
  error_code_ = 0;
  error_register_ = 0;
  following_error_time_ = 0.0;
  enter(DriveState::kSwitchOnDisabled);                          // 15
  if (tx_ != nullptr) emcy(canopen::emcy_code::kNoError, *tx_);  // error reset (CiA 301 §7.2.7.1)
}

MotorStops SimulatedDrive::Impl::stops() const noexcept {
  MotorStops stops{hard_lower_, hard_upper_, blocked_.load(std::memory_order_relaxed)};
  const double obstacle = obstacle_.load(std::memory_order_relaxed);
  if (!std::isnan(obstacle)) stops.lower = std::max(stops.lower, obstacle);
  return stops;
}

bool SimulatedDrive::Impl::following_error_exceeded() const noexcept {
  return following_error_window_ != kFollowingErrorOff &&
         std::abs(demand_ - motor_.position()) > static_cast<double>(following_error_window_);
}

void SimulatedDrive::Impl::integrate(double dt) noexcept {
  const MotorStops where = stops();
  switch (state_) {
    case DriveState::kOperationEnabled: {
      if (mode_display_ == static_cast<std::int8_t>(canopen::OperationMode::kProfilePosition)) {
        if (buffered_ && !profile_.active()) {
          profile_.start(buffered_target_);
          buffered_ = false;
          setpoint_acknowledged_ = (controlword_ & canopen::cw::kNewSetPoint) != 0;
        }
        profile_.step(dt, std::min<double>(profile_velocity_, limits_.max_velocity),
                      std::min<double>(profile_acceleration_, limits_.max_acceleration), halted());
        demand_ = profile_.position();
        demand_velocity_ = profile_.velocity();
      } else if (mode_display_ !=
                 static_cast<std::int8_t>(canopen::OperationMode::kCyclicSynchronousPosition)) {
        demand_velocity_ = 0.0;
      }
      motor_.follow(demand_, demand_velocity_, dt, limits_, where);
      if (following_error_exceeded()) {
        following_error_time_ += dt;
        if (following_error_time_ * 1000.0 > following_error_timeout_) {
          enter_fault(canopen::emcy_code::kFollowingError, canopen::error_register::kDeviceProfile);
        }
      } else {
        following_error_time_ = 0.0;
      }
      break;
    }
    case DriveState::kQuickStopActive:
    case DriveState::kFaultReactionActive:
      if (!ramping_) {
        motor_.follow(demand_, 0.0, dt, limits_, where);  // quick stop active, at rest: holding
        break;
      }
      if (motor_.brake(state_ == DriveState::kQuickStopActive ? quick_stop_deceleration()
                                                              : static_cast<double>(quick_stop_decel_),
                       dt, where)) {
        ramping_ = false;
        demand_ = motor_.position();
        demand_velocity_ = 0.0;
        if (state_ == DriveState::kFaultReactionActive) {
          enter(DriveState::kFault);  // 14
        } else if (quick_stop_option_ <= 4) {
          enter(DriveState::kSwitchOnDisabled);  // 12
        }
      } else {
        demand_ = motor_.position();
        demand_velocity_ = 0.0;
      }
      break;
    default:
      motor_.release();
      demand_ = motor_.position();
      demand_velocity_ = 0.0;
      break;
  }
}

std::uint16_t SimulatedDrive::Impl::statusword() const noexcept {
  // Table 31's state bits, in the order of DriveState.
  constexpr std::uint16_t kReady = sw::kReadyToSwitchOn | sw::kSwitchedOn | sw::kOperationEnabled;
  constexpr std::array<std::uint16_t, 8> kStateBits = {
      0x0000,                                                   // not ready to switch on
      sw::kSwitchOnDisabled,                                    // switch on disabled
      sw::kQuickStop | sw::kReadyToSwitchOn,                    // ready to switch on
      sw::kQuickStop | sw::kReadyToSwitchOn | sw::kSwitchedOn,  // switched on
      sw::kQuickStop | kReady,                                  // operation enabled
      kReady,                                                   // quick stop active
      static_cast<std::uint16_t>(kReady | sw::kFault),          // fault reaction active
      sw::kFault,                                               // fault
  };
  static_assert(static_cast<int>(DriveState::kFault) == 7);
  auto word = kStateBits[static_cast<std::size_t>(state_)];
  // The supply is always on, and the drive always takes the controlword from the bus.
  word |= sw::kVoltageEnabled | sw::kRemote;
  const double position = motor_.position();
  if (state_ == DriveState::kOperationEnabled) {
    const bool csp =
        mode_display_ == static_cast<std::int8_t>(canopen::OperationMode::kCyclicSynchronousPosition);
    const bool pp = mode_display_ == static_cast<std::int8_t>(canopen::OperationMode::kProfilePosition);
    const double window = config_.position_window;
    // PP: at the target, or halted (bit 8) and at rest.
    if (pp && ((!profile_.active() && std::abs(profile_.target() - position) <= window) ||
               (halted() && profile_.velocity() == 0.0))) {
      word |= sw::kTargetReached;
    }
    if (csp && std::abs(demand_ - position) <= window) word |= sw::kTargetReached;
    if (csp || (pp && setpoint_acknowledged_)) word |= sw::kOperationModeSpecific12;
    if (following_error_exceeded()) word |= sw::kFollowingError;
  } else if (state_ == DriveState::kQuickStopActive && !ramping_) {
    word |= sw::kTargetReached;
  }
  return word;
}

void SimulatedDrive::Impl::refresh() noexcept {
  position_actual_ = saturate_i32(motor_.position());
  velocity_actual_ = saturate_i32(motor_.velocity());
  following_error_actual_ = saturate_i32(demand_ - motor_.position());
  if (motor_.pressing()) {
    current_actual_ = static_cast<std::int16_t>(demand_ < motor_.position() ? -config_.contact_current
                                                                            : config_.contact_current);
  } else if (std::abs(motor_.velocity()) >= 1.0) {  // the lag's creep below a count per second is rest
    current_actual_ =
        static_cast<std::int16_t>(motor_.velocity() < 0 ? -config_.moving_current : config_.moving_current);
  } else {
    current_actual_ = 0;
  }
  statusword_ = statusword();
}

// ------------------------------------------------------------ public API

SimulatedDrive::SimulatedDrive(const DriveConfig& config) : impl_(std::make_unique<Impl>(config)) {}
SimulatedDrive::~SimulatedDrive() = default;

void SimulatedDrive::on_frame(const can::CanFrame& frame, can::Transmitter& tx) noexcept {
  impl_->tx_ = &tx;
  impl_->on_frame(frame, tx);
  impl_->tx_ = nullptr;
}
void SimulatedDrive::on_time(can::Transmitter& tx) noexcept {
  impl_->tx_ = &tx;
  impl_->on_time(tx);
  impl_->tx_ = nullptr;
}

canopen::NodeId SimulatedDrive::node_id() const noexcept { return impl_->config_.node_id; }

DriveSnapshot SimulatedDrive::snapshot() const noexcept {
  const Impl& d = *impl_;
  return DriveSnapshot{d.nmt_,
                       d.state_,
                       d.statusword_,
                       d.mode_display_,
                       d.position_actual_,
                       d.velocity_actual_,
                       d.following_error_actual_,
                       d.current_actual_,
                       d.error_code_,
                       d.error_register_,
                       d.motor_.position()};
}

void SimulatedDrive::inject_fault(std::uint16_t code, std::uint8_t error_register, bool persistent) noexcept {
  impl_->pending_fault_.store(
      1U << 31 | (persistent ? 1U << 30 : 0U) | std::uint32_t{error_register} << 16 | code,
      std::memory_order_relaxed);
}
void SimulatedDrive::clear_fault_cause() noexcept {
  impl_->clear_cause_.store(true, std::memory_order_relaxed);
}
void SimulatedDrive::set_silence(Silence silence) noexcept {
  impl_->silence_.store(silence, std::memory_order_relaxed);
}
void SimulatedDrive::set_never_boot(bool never_boot) noexcept {
  impl_->never_boot_.store(never_boot, std::memory_order_relaxed);
}
void SimulatedDrive::set_blocked(bool blocked) noexcept {
  impl_->blocked_.store(blocked, std::memory_order_relaxed);
}
void SimulatedDrive::set_drop_tpdos(bool drop) noexcept {
  impl_->drop_tpdos_.store(drop, std::memory_order_relaxed);
}
void SimulatedDrive::set_sdo_abort(std::uint16_t index, std::uint32_t code) noexcept {
  impl_->sdo_abort_code_.store(code, std::memory_order_relaxed);
  impl_->sdo_abort_.store(index, std::memory_order_relaxed);
}
void SimulatedDrive::set_lower_obstacle(double counts) noexcept {
  impl_->obstacle_.store(counts, std::memory_order_relaxed);
}
double SimulatedDrive::counts_per_unit() const noexcept { return impl_->config_.counts_per_unit; }

}  // namespace softgrasp::canopen_sim
