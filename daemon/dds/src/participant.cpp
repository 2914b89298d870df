#include "softgrasp/dds/participant.hpp"

#include <fmt/format.h>
#include <sys/resource.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>

#include "softgrasp/core/error.hpp"
#include "softgrasp/core/text.hpp"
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
  // A directory, a FIFO or a device is named as such: Cyclone would block on
  // a FIFO or fail with a parse error that does not say why.
  if (const auto why = core::not_a_regular_file(file)) {
    throw core::InputError(
        fmt::format("{}: cannot use it as the DDS config file: {} ({}); expected a Cyclone DDS XML such as "
                    "config/dds/loopback.xml",
                    core::escaped(file.string()), core::escaped(*why), origin));
  }
  std::ifstream in(file);
  if (!in) {
    throw core::InputError(
        fmt::format("{}: DDS config file not readable ({})", core::escaped(file.string()), origin));
  }
}

// Cyclone DDS opens sockets, a wake-up pipe per thread and an event fd when a
// domain starts; with too few descriptors left it fails as if the XML were
// wrong, or (0.10.2, measured: RLIMIT_NOFILE 10) crashes in rtps_init. So the
// headroom is checked first and a shortage is reported as what it is.
constexpr std::uintmax_t kMinFreeDescriptors = 64;

void require_descriptor_headroom(std::string_view subject) {
  rlimit limit{};
  if (::getrlimit(RLIMIT_NOFILE, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return;
  std::error_code ec;
  std::uintmax_t open = 0;
  for (auto it = std::filesystem::directory_iterator("/proc/self/fd", ec);
       !ec && it != std::filesystem::directory_iterator(); it.increment(ec)) {
    ++open;
  }
  if (ec) return;  // no /proc: Cyclone's own error will have to do
  const std::uintmax_t free = limit.rlim_cur > open ? limit.rlim_cur - open : 0;
  if (free >= kMinFreeDescriptors) return;
  throw core::SystemError(
      fmt::format("DDS: cannot start {}: only {} file descriptors free (limit {}, {} open), Cyclone DDS "
                  "needs at least {}; raise the limit (ulimit -n, or LimitNOFILE= in the unit)",
                  subject, free, limit.rlim_cur, open, kMinFreeDescriptors),
      EMFILE);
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
  require_descriptor_headroom(fmt::format("domain {}", settings.domain_id));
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
  require_descriptor_headroom(subject);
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
