#include "softgrasp/qp/status.hpp"

namespace softgrasp::qp {

std::string_view to_string(Status status) noexcept {
  switch (status) {
    case Status::solved:
      return "solved";
    case Status::solved_inaccurate:
      return "solved_inaccurate";
    case Status::primal_infeasible:
      return "primal_infeasible";
    case Status::dual_infeasible:
      return "dual_infeasible";
    case Status::max_iterations:
      return "max_iterations";
    case Status::time_limit:
      return "time_limit";
    case Status::invalid_input:
      return "invalid_input";
    case Status::numerical_error:
      return "numerical_error";
  }
  return "unknown";
}

}  // namespace softgrasp::qp
