#pragma once
// What the minimizers share: when to stop, and the report every run ends with.
#include <Eigen/Core>
#include <functional>
#include <limits>
#include <string>

namespace erythro::minimizers {

struct Tolerances {
  // Converged when the RMS vertex force is at most residual_rms_pN and the largest at most
  // residual_max_pN (either may be +inf to disable it) ...
  double residual_rms_pN = 1e-6;
  double residual_max_pN = std::numeric_limits<double>::infinity();
  // ... or, if > 0, when an iteration changes the energy by at most energy_rel relative to it.
  double energy_rel = 0;
  int max_iterations = 10000;
  double max_wall_s = std::numeric_limits<double>::infinity();
};

enum class StopReason {
  residual,       // the force residual is below tolerance: converged
  energy_change,  // the relative energy change is below tolerance
  max_iterations,
  time_limit,
  line_search,  // no step along the search direction lowers the energy any more
  infeasible_start,
  solver_failure,  // the library reported an error
};
const char* to_string(StopReason r);
inline bool converged(StopReason r) {
  return r == StopReason::residual || r == StopReason::energy_change;
}

// Wall time by phase (s); L-BFGS fills only `evaluation`.
struct Timings {
  double assembly = 0, factorization = 0, solve = 0, line_search = 0, evaluation = 0;
};

struct Report {
  std::string solver;
  StopReason stop = StopReason::max_iterations;
  std::string message;  // one line: how the run ended, in words
  int iterations = 0, evaluations = 0, factorizations = 0, pcg_iterations = 0;
  int convex_steps = 0;  // Newton steps on the convex approximation (the exact Hessian was not PD)
  double energy = 0, residual_rms_pN = 0, residual_max_pN = 0, wall_s = 0;
  Timings time;
};

// The end of a first-order run (FIRE, damped CGMD): why it stopped, in words, the energy and,
// where it is finite, the residual of the gradient g, and the wall time (all evaluation).
Report finish_run(Report r, StopReason why, std::string message, double energy,
                  const Eigen::VectorXd& g, double wall_s);

// Called after each iteration (for progress output).
struct Progress {
  int iteration;
  double energy, residual_rms_pN, residual_max_pN, step, wall_s;
  const char* note = "";                       // e.g. which Hessian the Newton step used
  int factorizations = 0, pcg_iterations = 0;  // so far (Newton)
  double shift = 0;                            // relative Levenberg-Marquardt shift (Newton)
};
using ProgressCallback = std::function<void(const Progress&)>;

}  // namespace erythro::minimizers
