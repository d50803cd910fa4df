#include "minimizers/solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/units.hpp"
#include "minimizers/problem.hpp"

namespace erythro::minimizers {

const char* to_string(StopReason r) {
  switch (r) {
    case StopReason::residual:
      return "residual";
    case StopReason::accuracy:
      return "accuracy";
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
    case StopReason::saddle:
      return "saddle";
  }
  return "?";
}

const char* to_string(Minimum m) {
  switch (m) {
    case Minimum::unverified:
      return "unverified";
    case Minimum::verified:
      return "verified";
    case Minimum::saddle:
      return "saddle";
  }
  return "?";
}

bool correction_met(const Tolerances& tol, const std::vector<Estimate>& estimates,
                    double decrement_pN_nm) {
  if (tol.decrement_kBT > 0 && !(decrement_pN_nm <= tol.decrement_kBT * core::units::kBT))
    return false;
  if (tol.goal && tol.accuracy_rel > 0)
    for (const Estimate& e : estimates)
      if (!(std::abs(e.error) <= tol.accuracy_rel * std::max(std::abs(e.value), e.scale)))
        return false;
  return true;
}

std::string converged_message(const Residual& res, const char* qualifier) {
  char buf[192];
  std::snprintf(buf, sizeof buf, "converged%s: force residual %.3g pN RMS, %.3g pN max", qualifier,
                res.rms, res.max);
  return buf;
}

std::optional<Stop> first_order_stop(const Tolerances& tol, const Residual& res, int steps,
                                     double wall_s) {
  if (tol.residual_met(res.rms, res.max)) return Stop{StopReason::residual, converged_message(res)};
  if (steps >= tol.max_iterations)
    return Stop{StopReason::max_iterations, "stopped after the maximum number of steps"};
  if (wall_s > tol.max_wall_s) return Stop{StopReason::time_limit, "stopped at the time limit"};
  return std::nullopt;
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
