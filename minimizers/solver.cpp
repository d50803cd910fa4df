#include "minimizers/solver.hpp"

namespace erythro::minimizers {

const char* to_string(StopReason r) {
  switch (r) {
    case StopReason::residual:
      return "residual";
    case StopReason::energy_change:
      return "energy_change";
    case StopReason::max_iterations:
      return "max_iterations";
    case StopReason::time_limit:
      return "time_limit";
    case StopReason::line_search:
      return "line_search";
    case StopReason::infeasible_start:
      return "infeasible_start";
    case StopReason::solver_failure:
      return "solver_failure";
  }
  return "?";
}

}  // namespace erythro::minimizers
