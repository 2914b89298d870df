#pragma once
// A DDS domain participant configured from a Cyclone XML file.
//
// Configuration source, in this order:
//  - ParticipantSettings::config_file if set (the cell config's dds.config_file,
//    a CLI --dds-config): must exist and parse, else core::InputError naming it;
//  - otherwise the CYCLONEDDS_URI environment variable (as Cyclone itself);
//    a file it names must exist, else core::InputError;
//  - otherwise Cyclone's defaults (NOT loopback-only: tests and the demo
//    always pass config/dds/loopback.xml).
// A process can hold several participants on one domain; they share the
// domain's configuration (the first one fixes it; a different file for the
// same domain in the same process is a core::InputError).

#include <cstdint>
#include <string>

#include "softgrasp/core/error.hpp"
#include "softgrasp/dds/entity.hpp"

namespace softgrasp::dds {

struct ParticipantSettings {
  std::string config_file;  ///< Cyclone XML; "" = CYCLONEDDS_URI / defaults
  std::uint32_t domain_id = 0;
};

/// What `softgraspd --check-config` asks of the DDS configuration: Cyclone
/// parses it and sets the domain up (dds_create_domain, then deleted)
/// without creating a participant, so nothing is announced or sent on any
/// network. A file that does not exist, does not parse or that Cyclone
/// refuses (unknown element, an interface the host does not have) is a
/// core::InputError naming it; Cyclone prints the line on stderr.
/// Cyclone's defaults (no file, no CYCLONEDDS_URI) are not checked.
void check_configuration(const ParticipantSettings& settings);

class Participant {
 public:
  explicit Participant(const ParticipantSettings& settings = {});
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;
  ~Participant();

  [[nodiscard]] dds_entity_t handle() const noexcept { return participant_.get(); }
  [[nodiscard]] std::uint32_t domain_id() const noexcept { return domain_id_; }
  /// Where the configuration came from ("file:///...", "CYCLONEDDS_URI=...", "defaults").
  [[nodiscard]] const std::string& config_source() const noexcept { return config_source_; }

 private:
  std::uint32_t domain_id_;
  std::string config_source_;
  bool holds_domain_ = false;
  Entity participant_;
};

}  // namespace softgrasp::dds
