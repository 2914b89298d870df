#include "softgrasp/ipc/read_status.hpp"

namespace softgrasp::ipc {

std::string_view to_string(Status status) noexcept {
  switch (status) {
    case Status::kFresh:
      return "fresh";
    case Status::kStale:
      return "stale";
    case Status::kEmpty:
      return "empty";
    case Status::kBusy:
      return "busy";
    case Status::kTorn:
      return "torn";
    case Status::kAbsent:
      return "absent";
    case Status::kIncompatible:
      return "incompatible";
  }
  return "unknown";
}

}  // namespace softgrasp::ipc
