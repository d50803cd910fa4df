#include "minimizers/fire.hpp"

#include <chrono>
#include <cmath>

namespace erythro::minimizers {

Report fire(const Problem& problem, Eigen::VectorXd& x, const FireOptions& o) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto since = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  Report r;
  r.solver = "fire";
  const Tolerances& tol = o.tolerances;
  Eigen::VectorXd g, v = Eigen::VectorXd::Zero(x.size()), trial;
  double e = problem.value(x, &g);
  ++r.evaluations;
  auto finish = [&](StopReason why, const std::string& message) {
    return finish_run(r, why, message, e, g, since());
  };
  if (!std::isfinite(e))
    return finish(StopReason::infeasible_start,
                  "the start is outside the energy's domain: " + problem.describe_infeasibility(x));
  CgmdSettings rule;
  rule.mass_Da = o.mass_Da;
  rule.dt_ns = o.dt_ns;
  rule.omega_dt = o.omega_dt;
  const double dt0 = cgmd_time_step(problem, x, rule);
  const double m = o.mass_Da * kPnNs2PerNmPerDalton;
  double dt = dt0, alpha = o.alpha_start, e_window = e;
  int since_reset = 0, refused_at_min = 0;
  for (r.iterations = 0;; ++r.iterations) {
    const Residual res = residual(g);
    if (auto stop = first_order_stop(tol, res, r.iterations, since()))
      return finish(stop->why, stop->message);
    if (tol.energy_rel > 0 && r.iterations > 0 && r.iterations % 100 == 0) {
      if (std::abs(e_window - e) <= tol.energy_rel * std::abs(e))
        return finish(StopReason::energy_change,
                      "converged: relative energy change over 100 steps below tolerance");
      e_window = e;
    }
    if (o.observe && o.observe_every > 0 && r.iterations % o.observe_every == 0)
      o.observe(r.iterations, x);
    if (o.progress && r.iterations % o.progress_every == 0)
      o.progress({r.iterations, e, res.rms, res.max, dt, since(), "", 0, 0, 0});
    // The power of the force, and the FIRE mixing of the velocity towards it.
    const double power = -g.dot(v);
    if (power > 0) {
      const double gn = g.norm();
      if (gn > 0) v = (1 - alpha) * v - (alpha * v.norm() / gn) * g;
      if (++since_reset > o.delay) {
        dt = std::min(dt * o.grow, o.dt_max_factor * dt0);
        alpha *= o.alpha_shrink;
      }
    } else {
      // Uphill: half a step back, stop, shorten the step, restart the mixing (FIRE 2.0). If
      // half a step back left the domain, stay where the last step ended (it is feasible).
      trial = x - 0.5 * dt * v;
      Eigen::VectorXd g_back;
      const double e_back = problem.value(trial, &g_back);
      ++r.evaluations;
      if (std::isfinite(e_back)) {
        x.swap(trial);
        g.swap(g_back);
        e = e_back;
      }
      v.setZero();
      dt = std::max(dt * o.shrink, o.dt_min_factor * dt0);
      alpha = o.alpha_start;
      since_reset = 0;
    }
    // Semi-implicit Euler: the velocity first, then the positions with it.
    v -= (dt / m) * g;
    trial = x + dt * v;
    const double e_trial = problem.value(trial, &g);
    ++r.evaluations;
    if (!std::isfinite(e_trial)) {
      // Outside the domain: treat like an uphill step, from the accepted point.
      v.setZero();
      dt = std::max(dt * o.shrink, o.dt_min_factor * dt0);
      alpha = o.alpha_start;
      since_reset = 0;
      e = problem.value(x, &g);
      ++r.evaluations;
      if (dt <= o.dt_min_factor * dt0 && ++refused_at_min > 50)
        return finish(StopReason::line_search,
                      "every step leaves the energy's domain at the smallest time step");
      continue;
    }
    x.swap(trial);
    e = e_trial;
  }
}

}  // namespace erythro::minimizers
