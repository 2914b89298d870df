#pragma once
// One request to the daemon over DDS and its answer (docs/topics.md):
// `cmd` writes a Command, `goal` a Goal; softgraspd answers each with a
// CommandReply carrying the request's id (accepted, or rejected with the
// reason). The reply reader is created first (the answer may come back at
// once); the request is written once the daemon's reader matched; replies
// with other ids (the transient-local history, other tools) are skipped.

#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <optional>
#include <string_view>

#include "commands.hpp"
#include "softgrasp/dds/endpoint.hpp"
#include "softgrasp/dds/errors.hpp"
#include "softgrasp/dds/sample_text.hpp"

namespace softgrasp::cli {

/// Writes `request` (its request_id set) on `Topic` and waits, within
/// `options.timeout_s` in all, for the reply with that id. The reply, or
/// nullopt with the reason on stderr ("softgrasp COMMAND: no daemon on
/// '<topic>' within S s" / "no reply to WHAT (request N) within S s" /
/// the write failed) and the exit code in `exit_code` (kExitTimeout,
/// kExitFailed). `on_sent` runs once the request is written. DDS setup
/// errors throw (core::InputError for a bad --dds-config).
template <class Topic, class OnSent>
std::optional<messages::CommandReply> request_reply(const DdsCliOptions& dds_options, double timeout_s,
                                                    std::string_view command, std::string_view what,
                                                    const typename Topic::Sample& request, int& exit_code,
                                                    OnSent&& on_sent) {
  const auto until = std::chrono::steady_clock::now() + dds::seconds(timeout_s);
  const dds::Participant participant(dds::ParticipantSettings{dds_options.config, dds_options.domain});
  dds::Reader<dds::CommandReplyTopic> replies(participant, dds_options.prefix);
  dds::Writer<Topic> requests(participant, dds_options.prefix);
  if (!requests.wait_for_readers(1, until - std::chrono::steady_clock::now())) {
    fmt::print(stderr, "softgrasp {}: no daemon on '{}' within {} s ({})\n", command, requests.name(),
               timeout_s, participant.config_source());
    exit_code = kExitTimeout;
    return std::nullopt;
  }
  if (const dds_return_t rc = requests.write(request); rc != DDS_RETCODE_OK) {
    fmt::print(stderr, "softgrasp {}: writing the {} failed: {}\n", command, what, dds::retcode_text(rc));
    exit_code = kExitFailed;
    return std::nullopt;
  }
  on_sent();
  messages::CommandReply reply;
  for (;;) {
    const auto left = until - std::chrono::steady_clock::now();
    if (left <= std::chrono::nanoseconds::zero() ||
        replies.take_within(reply, left) != dds::TakeResult::kSample) {
      fmt::print(stderr, "softgrasp {}: no reply to {} (request {}) within {} s\n", command, what,
                 request.request_id, timeout_s);
      exit_code = kExitTimeout;
      return std::nullopt;
    }
    if (reply.request_id == request.request_id) return reply;
  }
}

}  // namespace softgrasp::cli
