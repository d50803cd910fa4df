#include "minimizers/solver.hpp"

#include <cmath>

#include "minimizers/problem.hpp"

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

Report finish_run(Report r, StopReason why, std::string message, double energy,
                  const Eigen::VectorXd& g, double wall_s) {
  r.stop = why;
  r.message = std::move(message);
  r.energy = energy;
  if (std::isfinite(energy)) {
    const Residual res = residual(g);
    r.residual_rms_pN = res.rms;
    r.residual_max_pN = res.max;
  }
  r.wall_s = wall_s;
  r.time.evaluation = wall_s;
  return r;
}

}  // namespace erythro::minimizers
