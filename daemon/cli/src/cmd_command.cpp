// `softgrasp cmd plan|start|pause|resume|stop|abort|reset`: one Command to
// the daemon over DDS, then its CommandReply (matched by request id),
// bounded by --timeout. Exit 0 if accepted, kExitFailed if rejected,
// kExitTimeout if no daemon matched or no reply came.

#include <fmt/format.h>

#include <cstdio>
#include <string_view>

#include "commands.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/dds/endpoint.hpp"
#include "softgrasp/dds/errors.hpp"
#include "softgrasp/dds/sample_text.hpp"

namespace softgrasp::cli {

using dds::seconds;
using dds::text_of;

int run_cmd(const CmdOptions& options) {
  const std::string_view name = dds::command_name(options.command);
  try {
    const auto until = std::chrono::steady_clock::now() + seconds(options.timeout_s);
    const dds::Participant participant(dds::ParticipantSettings{options.dds.config, options.dds.domain});
    // The reply reader first: the daemon's reply may come back at once.
    dds::Reader<dds::CommandReplyTopic> replies(participant, options.dds.prefix);
    dds::Writer<dds::CommandTopic> commands(participant, options.dds.prefix);
    if (!commands.wait_for_readers(1, until - std::chrono::steady_clock::now())) {
      fmt::print(stderr, "softgrasp cmd: no daemon on '{}' within {} s ({})\n", commands.name(),
                 options.timeout_s, participant.config_source());
      return kExitTimeout;
    }
    messages::Command command;
    command.request_id = dds::new_request_id();
    command.kind = options.command;
    if (const dds_return_t rc = commands.write(command); rc != DDS_RETCODE_OK) {
      fmt::print(stderr, "softgrasp cmd: writing the command failed: {}\n", dds::retcode_text(rc));
      return kExitFailed;
    }
    messages::CommandReply reply;
    for (;;) {
      const auto left = until - std::chrono::steady_clock::now();
      if (left <= std::chrono::nanoseconds::zero() ||
          replies.take_within(reply, left) != dds::TakeResult::kSample) {
        fmt::print(stderr, "softgrasp cmd: no reply to {} (request {}) within {} s\n", name,
                   command.request_id, options.timeout_s);
        return kExitTimeout;
      }
      if (reply.request_id == command.request_id) break;  // older replies (transient local) are not ours
    }
    fmt::print("{} {}: {}\n", name, reply.accepted ? "accepted" : "rejected", text_of(reply.reason));
    return reply.accepted ? kExitOk : kExitFailed;
  } catch (...) {
    return report_exception("cmd");
  }
}

}  // namespace softgrasp::cli
