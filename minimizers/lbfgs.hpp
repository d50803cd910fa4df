#pragma once
// Limited-memory BFGS through NLopt (its NLOPT_LD_LBFGS, Luksan's implementation).
//
// NLopt knows nothing of the energy's domain: a trial point outside it gets the value +inf (its
// line search then shortens the step), and the run keeps the best feasible point it has seen.
// NLopt stops on its own criteria (relative energy change, or when rounding limits its line
// search, or with its generic FAILURE when the line search keeps hitting +inf, as after a
// large random perturbation of the start); if the force residual is still above tolerance then,
// the run restarts from the best point with a fresh memory, a few times, and otherwise reports
// why it stopped.
#include "minimizers/problem.hpp"
#include "minimizers/solver.hpp"

namespace erythro::minimizers {

struct LbfgsOptions {
  // max_iterations counts energy evaluations for L-BFGS (NLopt's maxeval).
  Tolerances tolerances;
  int memory = 10;  // correction pairs kept
  int restarts = 5;
  ProgressCallback progress;  // called every `progress_every` evaluations
  int progress_every = 100;
};

Report lbfgs(const Problem& problem, Eigen::VectorXd& x, const LbfgsOptions& options = {});

}  // namespace erythro::minimizers
