#include "softgrasp/loop/bounded_text.hpp"

#include <cstdarg>
#include <cstdio>
#include <cstring>

namespace softgrasp::loop {

void set_text(messages::BoundedText& text, const char* format, ...) noexcept {
  va_list args;
  va_start(args, format);
  const int n = std::vsnprintf(text.chars.data(), text.chars.size(), format, args);
  va_end(args);
  if (n < 0) text.chars[0] = '\0';
}

std::string_view view(const messages::BoundedText& text) noexcept {
  return {text.chars.data(), ::strnlen(text.chars.data(), text.chars.size())};
}

const char* to_string(messages::Mode mode) noexcept {
  using messages::Mode;
  switch (mode) {
    case Mode::kIdle:
      return "idle";
    case Mode::kPlanned:
      return "planned";
    case Mode::kApproaching:
      return "approaching";
    case Mode::kManipulating:
      return "manipulating";
    case Mode::kConverged:
      return "converged";
    case Mode::kStalled:
      return "stalled";
    case Mode::kPaused:
      return "paused";
    case Mode::kFault:
      return "fault";
  }
  return "unknown";
}

const char* to_string(messages::CommandKind kind) noexcept {
  using messages::CommandKind;
  switch (kind) {
    case CommandKind::kPlan:
      return "plan";
    case CommandKind::kStart:
      return "start";
    case CommandKind::kPause:
      return "pause";
    case CommandKind::kResume:
      return "resume";
    case CommandKind::kStop:
      return "stop";
    case CommandKind::kAbort:
      return "abort";
    case CommandKind::kReset:
      return "reset";
  }
  return "unknown";
}

}  // namespace softgrasp::loop
