#pragma once
// What the minimizers share: when to stop, and the report every run ends with.
#include <Eigen/Core>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace erythro::minimizers {

// An observable of the state and the a-posteriori estimate of its error: `error` is the change
// the next Newton correction dx = -H^-1 g would make to it (to first order grad(q) . dx, the
// error of q at x against the nearby minimum; docs/model.md, "Certified equilibria").
struct Estimate {
  std::string name;  // with its unit, e.g. "axial_um"
  double value = 0, error = 0;
  // The accuracy is relative to max(|value|, scale): a scale keeps a value that may pass
  // through zero (a total energy with the loads' work, a closing dimple) judged by its size.
  double scale = 0;
};

// A goal-oriented stopping rule's observables: the numbers a study reports, each with the
// change a correction dx at x (gradient g there) would make to it.
class Goal {
 public:
  virtual ~Goal() = default;
  virtual std::vector<Estimate> estimate(const Eigen::VectorXd& x, const Eigen::VectorXd& g,
                                         const Eigen::VectorXd& dx) const = 0;
};

// When a run is converged: every criterion that is on holds.
struct Tolerances {
  // The RMS vertex force at most residual_rms_pN and the largest at most residual_max_pN
  // (either may be +inf to switch it off) ...
  double residual_rms_pN = 1e-6;
  double residual_max_pN = std::numeric_limits<double>::infinity();
  // ... if > 0, the Newton decrement: the energy the quadratic model still expects to gain,
  // g^T H^-1 g / 2, at most this many kBT ...
  double decrement_kBT = 0;
  // ... and, if > 0 and there is a goal, every observable's error estimate at most
  // accuracy_rel of its value (of max(|value|, scale)). The goal's estimates are reported
  // whenever there is one.
  const Goal* goal = nullptr;
  double accuracy_rel = 0;
  // Or, if > 0, when an iteration changes the energy by at most energy_rel relative to it.
  double energy_rel = 0;
  int max_iterations = 10000;
  double max_wall_s = std::numeric_limits<double>::infinity();

  // Whether the criteria beyond the residual are on (they need a Newton correction).
  bool needs_correction() const { return decrement_kBT > 0 || (goal && accuracy_rel > 0); }
  bool residual_met(double rms, double max) const {
    return rms <= residual_rms_pN && max <= residual_max_pN;
  }
};

// Whether the estimates and the decrement (pN nm) meet the tolerances' goal and decrement.
bool correction_met(const Tolerances& tol, const std::vector<Estimate>& estimates,
                    double decrement_pN_nm);

enum class StopReason {
  residual,       // the force residual is below tolerance: a stationary point (Report::minimum)
  accuracy,       // ... and the error estimates and the Newton decrement too
  energy_change,  // the relative energy change is below tolerance
  max_iterations,
  time_limit,
  line_search,  // no step along the search direction lowers the energy any more
  infeasible_start,
  solver_failure,  // the library reported an error
  saddle,          // a stationary point that is not a minimum, and no way down from it was found
};
const char* to_string(StopReason r);
// First-order convergence: the run stopped at a stationary point by its criteria.
inline bool stationary(StopReason r) {
  return r == StopReason::residual || r == StopReason::accuracy || r == StopReason::energy_change;
}

// What a stationary point is (minimizers/certify.hpp): a local minimum verified by the inertia
// of the exact Hessian, a saddle (a non-rigid eigenvalue below the threshold), or unverified
// (the check was skipped, or could not be made, or the run did not converge).
enum class Minimum { unverified, verified, saddle };
const char* to_string(Minimum m);

// Wall time by phase (s); L-BFGS fills only `evaluation`.
struct Timings {
  double assembly = 0, factorization = 0, solve = 0, line_search = 0, evaluation = 0;
  double certificate = 0;  // the second-order check and the error estimates
};

struct Report {
  std::string solver;
  StopReason stop = StopReason::max_iterations;
  std::string message;  // one line: how the run ended, in words
  int iterations = 0, evaluations = 0, factorizations = 0, pcg_iterations = 0;
  int convex_steps = 0;  // Newton steps on the convex approximation (the exact Hessian was not PD)
  double energy = 0, residual_rms_pN = 0, residual_max_pN = 0, wall_s = 0;
  Timings time;

  // The certified ending (minimizers/certify.hpp).
  Minimum minimum = Minimum::unverified;
  bool verification_skipped = false;  // verify = false: unverified by request
  std::string minimum_note;           // why unverified, or how it was verified
  double lowest_eigenvalue = std::numeric_limits<double>::quiet_NaN();  // non-rigid, pN/nm
  double curvature_threshold = 0;  // pN/nm: verified means no eigenvalue below -threshold
  int rigid_modes = 0;             // excluded from the check: 3 translations + free rotations
  int escapes = 0;                 // saddles left along their negative-curvature direction
  int refinements = 0;             // re-runs with tighter tolerances for the accuracy goal
  double decrement_kBT = std::numeric_limits<double>::quiet_NaN();  // g^T H^-1 g / 2 at the end
  std::vector<Estimate> estimates;  // the goal's observables with their error estimates
};

// Converged: stationary by the stopping criteria and a verified minimum, or unverified because
// the check was skipped on request. Never at a saddle.
inline bool converged(const Report& r) {
  return stationary(r.stop) && (r.minimum == Minimum::verified ||
                                (r.minimum == Minimum::unverified && r.verification_skipped));
}

struct Residual;  // minimizers/problem.hpp

// How every solver says it stopped on the residual: "converged<qualifier>: force residual ...
// pN RMS, ... pN max".
std::string converged_message(const Residual& res, const char* qualifier = "");

// The checks that open every step of a first-order run (FIRE, damped CGMD), in order: the
// residual met, the step limit reached, the time limit passed. Why to stop, or nothing.
struct Stop {
  StopReason why;
  std::string message;
};
std::optional<Stop> first_order_stop(const Tolerances& tol, const Residual& res, int steps,
                                     double wall_s);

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
  double shift = 0;  // Levenberg-Marquardt shift (relative) or trust radius (Newton)
};
using ProgressCallback = std::function<void(const Progress&)>;

}  // namespace erythro::minimizers
