// `softgrasp cmd plan|start|pause|resume|stop|abort|reset`: one Command to
// the daemon over DDS, then its CommandReply (matched by request id),
// bounded by --timeout. Exit 0 if accepted, kExitFailed if rejected,
// kExitTimeout if no daemon matched or no reply came.

#include <fmt/format.h>

#include <string_view>

#include "commands.hpp"
#include "dds_request.hpp"
#include "softgrasp/dds/sample_text.hpp"

namespace softgrasp::cli {

int run_cmd(const CmdOptions& options) {
  try {
    const std::string_view name = dds::command_name(options.command);
    messages::Command command;
    command.request_id = dds::new_request_id();
    command.kind = options.command;
    int code = kExitOk;
    const auto reply =
        request_reply<dds::CommandTopic>(options.dds, options.timeout_s, "cmd", name, command, code, [] {});
    if (!reply) return code;
    fmt::print("{} {}: {}\n", name, reply->accepted ? "accepted" : "rejected", dds::text_of(reply->reason));
    return reply->accepted ? kExitOk : kExitFailed;
  } catch (...) {
    return report_exception("cmd");
  }
}

}  // namespace softgrasp::cli
