#include "softgrasp/dds/participant.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>

#include "softgrasp/core/error.hpp"
#include "softgrasp/dds/errors.hpp"

namespace softgrasp::dds {

namespace {

// Domains this process created explicitly (dds_create_domain), shared by
// all its participants on that domain; deleted with the last of them.
struct DomainEntry {
  dds_entity_t domain = 0;
  int participants = 0;
  std::string source;
};
std::mutex& domains_mutex() {
  static std::mutex m;
  return m;
}
std::map<std::uint32_t, DomainEntry>& domains() {
  static std::map<std::uint32_t, DomainEntry> d;
  return d;
}

void require_readable(const std::filesystem::path& file, std::string_view origin) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw core::InputError(
        fmt::format("{}: DDS config file not found ({}); expected a Cyclone DDS XML such as "
                    "config/dds/loopback.xml",
                    file.string(), origin));
  }
  std::ifstream in(file);
  if (!in)
    throw core::InputError(fmt::format("{}: DDS config file not readable ({})", file.string(), origin));
}

// The first element of a CYCLONEDDS_URI list if it names a file, else "".
std::string file_in_uri(std::string_view uri) {
  const std::size_t comma = uri.find(',');
  std::string_view first = uri.substr(0, comma);
  while (!first.empty() && first.front() == ' ') first.remove_prefix(1);
  if (first.empty() || first.front() == '<') return {};
  if (first.starts_with("file://")) first.remove_prefix(7);
  return std::string(first);
}

/// The configuration string for dds_create_domain and where it came from;
/// "" for Cyclone's defaults.
struct Source {
  std::string config;
  std::string shown;
};
Source configuration_source(const ParticipantSettings& settings) {
  if (!settings.config_file.empty()) {
    const std::filesystem::path file = std::filesystem::absolute(settings.config_file);
    require_readable(file, "dds.config_file");
    return {"file://" + file.string(), file.string()};
  }
  if (const char* uri = std::getenv("CYCLONEDDS_URI"); uri != nullptr && *uri != '\0') {
    if (const std::string file = file_in_uri(uri); !file.empty()) require_readable(file, "CYCLONEDDS_URI");
    return {uri, fmt::format("CYCLONEDDS_URI={}", uri)};
  }
  return {};
}

}  // namespace

void check_configuration(const ParticipantSettings& settings) {
  const Source source = configuration_source(settings);
  if (source.config.empty()) return;
  const dds_entity_t domain = dds_create_domain(settings.domain_id, source.config.c_str());
  if (domain == DDS_RETCODE_PRECONDITION_NOT_MET) return;  // this process has it already: it parsed
  if (domain < 0) {
    throw core::InputError(
        fmt::format("{}: Cyclone DDS rejected the configuration for domain {}: {} (see the Cyclone "
                    "messages above for the line)",
                    source.shown, settings.domain_id, retcode_text(domain)));
  }
  (void)dds_delete(domain);
}

Participant::Participant(const ParticipantSettings& settings) : domain_id_(settings.domain_id) {
  const auto subject = fmt::format("domain {}", domain_id_);
  if (!settings.config_file.empty()) {
    const std::filesystem::path file = std::filesystem::absolute(settings.config_file);
    require_readable(file, "dds.config_file");
    config_source_ = "file://" + file.string();
    const std::lock_guard lock(domains_mutex());
    auto& entry = domains()[domain_id_];
    if (entry.participants == 0) {
      const dds_entity_t domain = dds_create_domain(domain_id_, config_source_.c_str());
      if (domain < 0 && domain != DDS_RETCODE_PRECONDITION_NOT_MET) {
        domains().erase(domain_id_);
        throw core::InputError(
            fmt::format("{}: Cyclone DDS rejected the configuration for domain {}: {} (see the "
                        "Cyclone messages above for the line)",
                        file.string(), domain_id_, retcode_text(domain)));
      }
      // PRECONDITION_NOT_MET: the domain exists already (created implicitly
      // by someone else in this process); its configuration stands.
      entry.domain = domain > 0 ? domain : 0;
      entry.source = config_source_;
    } else if (entry.source != config_source_) {
      throw core::InputError(fmt::format("{}: domain {} is already configured from {} in this process",
                                         file.string(), domain_id_, entry.source));
    }
    ++entry.participants;
    holds_domain_ = true;
  } else if (const char* uri = std::getenv("CYCLONEDDS_URI"); uri != nullptr && *uri != '\0') {
    config_source_ = fmt::format("CYCLONEDDS_URI={}", uri);
    if (const std::string file = file_in_uri(uri); !file.empty()) require_readable(file, "CYCLONEDDS_URI");
  } else {
    config_source_ = "defaults";
  }

  const dds_entity_t p = dds_create_participant(domain_id_, nullptr, nullptr);
  if (p < 0) {
    if (holds_domain_) {
      const std::lock_guard lock(domains_mutex());
      auto& entry = domains()[domain_id_];
      if (--entry.participants == 0) {
        if (entry.domain > 0) (void)dds_delete(entry.domain);
        domains().erase(domain_id_);
      }
    }
    throw core::InputError(fmt::format("DDS: creating a participant on {} from {} failed: {}", subject,
                                       config_source_, retcode_text(p)));
  }
  participant_ = Entity(p);
}

Participant::~Participant() {
  participant_.reset();
  if (!holds_domain_) return;
  const std::lock_guard lock(domains_mutex());
  auto it = domains().find(domain_id_);
  if (it == domains().end()) return;
  if (--it->second.participants == 0) {
    if (it->second.domain > 0) (void)dds_delete(it->second.domain);
    domains().erase(it);
  }
}

}  // namespace softgrasp::dds
