#include "minimizers/lbfgs.hpp"

#include <nlopt.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

namespace erythro::minimizers {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct State {
  const Problem* problem;
  const LbfgsOptions* options;
  Clock::time_point start;
  Eigen::VectorXd x, g;            // scratch
  Eigen::VectorXd best_x, best_g;  // lowest feasible energy seen
  double best_f = std::numeric_limits<double>::infinity();
  int evaluations = 0, improvements = 0;
  bool converged = false;
  nlopt_opt opt = nullptr;
};

double objective(unsigned n, const double* xp, double* grad, void* data) {
  State& s = *static_cast<State*>(data);
  // NLopt checks its evaluation limit and a forced stop only between line searches: past the
  // budget the problem is not evaluated again, and the trial point is refused.
  if (s.opt && s.evaluations >= s.options->tolerances.max_iterations) {
    nlopt_force_stop(s.opt);
    if (grad) std::fill(grad, grad + n, 0.0);
    return std::numeric_limits<double>::infinity();
  }
  s.x = Eigen::Map<const Eigen::VectorXd>(xp, n);
  const double f = s.problem->value(s.x, &s.g);
  ++s.evaluations;
  if (!std::isfinite(f)) {
    if (grad) std::fill(grad, grad + n, 0.0);
    return std::numeric_limits<double>::infinity();
  }
  if (grad) Eigen::Map<Eigen::VectorXd>(grad, n) = s.g;
  const Tolerances& tol = s.options->tolerances;
  if (f < s.best_f) {
    s.best_f = f;
    s.best_x = s.x;
    s.best_g = s.g;
    ++s.improvements;
    const Residual r = residual(s.g);
    if (r.rms <= tol.residual_rms_pN && r.max <= tol.residual_max_pN) {
      s.converged = true;
      nlopt_force_stop(s.opt);
    }
  }
  if (s.opt && s.evaluations >= tol.max_iterations) nlopt_force_stop(s.opt);
  if (s.options->progress && s.evaluations % s.options->progress_every == 0) {
    const Residual r = residual(s.best_g);
    s.options->progress({s.evaluations, s.best_f, r.rms, r.max, 0.0, since(s.start)});
  }
  return f;
}

}  // namespace

Report lbfgs(const Problem& problem, Eigen::VectorXd& x, const LbfgsOptions& o) {
  State s;
  s.problem = &problem;
  s.options = &o;
  s.start = Clock::now();
  Report r;
  r.solver = "lbfgs";
  const Tolerances& tol = o.tolerances;
  const unsigned n = static_cast<unsigned>(problem.dimension());
  auto finish = [&](StopReason why, std::string message) {
    r.stop = why;
    r.message = std::move(message);
    r.evaluations = s.evaluations;
    r.iterations = s.improvements;
    r.energy = s.best_f;
    if (std::isfinite(s.best_f)) {
      x = s.best_x;
      const Residual res = residual(s.best_g);
      r.residual_rms_pN = res.rms;
      r.residual_max_pN = res.max;
    }
    r.wall_s = since(s.start);
    r.time.evaluation = r.wall_s;
    return r;
  };
  // The start itself.
  objective(n, x.data(), nullptr, &s);
  if (!std::isfinite(s.best_f))
    return finish(StopReason::infeasible_start,
                  "the start is outside the energy's domain: " + problem.describe_infeasibility(x));
  if (s.converged) return finish(StopReason::residual, "converged at the start");

  nlopt_result last = NLOPT_SUCCESS;
  for (int run = 0; run <= o.restarts; ++run) {
    s.opt = nlopt_create(NLOPT_LD_LBFGS, n);
    nlopt_set_min_objective(s.opt, objective, &s);
    nlopt_set_vector_storage(s.opt, static_cast<unsigned>(o.memory));
    if (tol.energy_rel > 0) nlopt_set_ftol_rel(s.opt, tol.energy_rel);
    const int left = tol.max_iterations - s.evaluations;
    nlopt_set_maxeval(s.opt, std::max(left, 1));
    if (std::isfinite(tol.max_wall_s))
      nlopt_set_maxtime(s.opt, std::max(tol.max_wall_s - since(s.start), 1e-3));
    std::vector<double> xv(s.best_x.data(), s.best_x.data() + n);
    double fmin = 0;
    last = nlopt_optimize(s.opt, xv.data(), &fmin);
    nlopt_destroy(s.opt);
    s.opt = nullptr;
    char buf[256];
    if (s.converged) return finish(StopReason::residual, converged_message(residual(s.best_g)));
    if (last == NLOPT_MAXEVAL_REACHED || s.evaluations >= tol.max_iterations)
      return finish(StopReason::max_iterations, "stopped after the maximum number of evaluations");
    if (last == NLOPT_MAXTIME_REACHED || since(s.start) > tol.max_wall_s)
      return finish(StopReason::time_limit, "stopped at the time limit");
    if (last == NLOPT_FTOL_REACHED && tol.energy_rel > 0)
      return finish(StopReason::energy_change, "converged: relative energy change below tolerance");
    if (last < 0 && last != NLOPT_ROUNDOFF_LIMITED && last != NLOPT_FAILURE) {
      std::snprintf(buf, sizeof buf, "NLopt failed: %s", nlopt_result_to_string(last));
      return finish(StopReason::solver_failure, buf);
    }
    // Otherwise NLopt's line search ran into rounding or the domain's wall (or it thinks it
    // converged): restart from the best point.
  }
  // Typically rounding: NLopt's line search compares energies, and near the minimum their
  // differences drown in the energy's last digits (about 1e-6 pN RMS on a 642-vertex cell,
  // tests/studies/test_stress.cpp), where Newton still converges on the residual.
  const Residual res = residual(s.best_g);
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "NLopt stopped (%s) at force residual %.3g pN RMS, above the tolerance %.3g, "
                "after %d restarts (rounding limits its energy-based line search; Newton "
                "converges further)",
                nlopt_result_to_string(last), res.rms, tol.residual_rms_pN, o.restarts);
  return finish(StopReason::line_search, buf);
}

}  // namespace erythro::minimizers
