#include "minimizers/newton.hpp"

#include <chrono>
#include <cmath>
#include <optional>
#include <string>

#include "base/error.hpp"
#include "core/units.hpp"

namespace erythro::minimizers {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
double mean_diag(const core::Hessian& M) {
  const double m = M.sparse.diagonal().cwiseAbs().mean();
  return m > 0 ? m : 1.0;
}
}  // namespace

// The preconditioner: a factorization of the Hessian (of `kind`) plus `shift` I at the iterate
// `at`. For the trust region it must be positive definite, so only the positive part of the
// low-rank term enters it there (Eq. 15's is indefinite).
struct Newton::Factor {
  HessianFactor hf;
  core::HessianKind kind = core::HessianKind::exact;
  Eigen::VectorXd at;
  bool usable(Eigen::Index rows) const { return hf.valid() && hf.rows() == rows; }
  bool factorize(const core::Hessian& H, double shift_abs, core::HessianKind k,
                 const Eigen::VectorXd& x, bool positive_definite) {
    if (!hf.factorize(H, shift_abs, {}, positive_definite)) return false;
    kind = k;
    at = x;
    return true;
  }
};

// The state of one minimize() call, shared by the two globalizations.
struct Newton::Run {
  const Problem& problem;
  const NewtonOptions& o;
  const Tolerances& tol;
  Factor& F;
  Eigen::VectorXd& x;
  Clock::time_point t_start = Clock::now();
  Report r;
  Eigen::VectorXd g, gn, xn;
  double f = 0, g0 = 0;
  core::Hessian H, Hc;  // the CG operator at x, and the convex approximation (when factorized)

  Run(const Problem& p, const NewtonOptions& options, Factor& factor, Eigen::VectorXd& x0)
      : problem(p), o(options), tol(options.tolerances), F(factor), x(x0) {
    r.solver = "newton";
  }

  Report finish(StopReason why, std::string message) {
    r.stop = why;
    r.message = std::move(message);
    r.energy = f;
    if (std::isfinite(f)) {
      const Residual res = residual(g);
      r.residual_rms_pN = res.rms;
      r.residual_max_pN = res.max;
    }
    r.wall_s = since(t_start);
    return r;
  }
  Report finish_converged(StopReason why) {
    return finish(why,
                  converged_message(residual(g),
                                    why == StopReason::accuracy ? " on the error estimates" : ""));
  }
  // The stopping checks that open every iteration of both globalizations: the residual at x,
  // whether it meets the tolerances, and the report to stop with, if any (converged on the
  // residual alone, an exactly stationary point, or a limit reached).
  struct Checks {
    Residual res;
    bool residual_ok = false;
    std::optional<Report> stop;
  };
  Checks check() {
    Checks c;
    c.res = residual(g);
    c.residual_ok = tol.residual_met(c.res.rms, c.res.max);
    // With an accuracy or decrement goal the residual alone does not end the run: the Newton
    // correction's estimates decide (correction_ok).
    if (c.residual_ok && !tol.needs_correction()) c.stop = finish_converged(StopReason::residual);
    // An exactly stationary point (a symmetric start): nothing for Newton to follow; the
    // certified ending tells a minimum from a saddle.
    else if (g.squaredNorm() == 0)
      c.stop = finish_converged(StopReason::residual);
    else if (r.iterations >= tol.max_iterations)
      c.stop = finish(StopReason::max_iterations, "stopped after the maximum number of iterations");
    else if (since(t_start) > tol.max_wall_s)
      c.stop = finish(StopReason::time_limit, "stopped at the time limit");
    return c;
  }
  bool assemble(core::Hessian& M, core::HessianKind k) {
    const auto t0 = Clock::now();
    const bool ok = problem.hessian(x, M, k);
    r.time.assembly += since(t0);
    return ok;
  }
  bool factor_once(const core::Hessian& M, double rel, core::HessianKind k, bool pd) {
    const auto t0 = Clock::now();
    const bool ok = F.factorize(M, rel * mean_diag(M), k, x, pd);
    ++r.factorizations;
    r.time.factorization += since(t0);
    return ok;
  }
  // The decrement and goal at x for the Newton correction dx (the CG solution): whether they
  // are met; the estimates are kept in the report.
  bool correction_ok(const Eigen::VectorXd& dx) {
    r.decrement_kBT = -0.5 * g.dot(dx) / core::units::kBT;
    r.estimates =
        tol.goal && tol.accuracy_rel > 0 ? tol.goal->estimate(x, g, dx) : std::vector<Estimate>{};
    return correction_met(tol, r.estimates, -0.5 * g.dot(dx));
  }
  void progress(double step, const char* note, double shift) {
    if (!o.progress) return;
    const Residual rn = residual(g);
    o.progress({r.iterations, f, rn.rms, rn.max, step, since(t_start), note, r.factorizations,
                r.pcg_iterations, shift});
  }
  // A full step that the energy would have let go further: try twice as far, keep the lower.
  // Only where the energy tells the steps apart, not at rounding level.
  void extrapolate(const Eigen::VectorXd& d, double& fn, double& alpha) {
    const double noise = 1e-12 * std::abs(f);
    if (!(fn < f - noise)) return;
    Eigen::VectorXd x2 = x + 2.0 * d, g2;
    const double f2 = problem.value(x2, &g2);
    ++r.evaluations;
    if (f2 < fn - noise) {
      xn.swap(x2);
      gn.swap(g2);
      fn = f2;
      alpha = 2.0;
    }
  }
  void accept(double fn) {
    x.swap(xn);
    g.swap(gn);
    f = fn;
    ++r.iterations;
  }

  Report trust_region();
  Report levenberg_marquardt();
};

namespace {

enum class Cg { interior, boundary, negative_curvature, max_iterations, bad_preconditioner };

struct Steihaug {
  Eigen::VectorXd s;
  Cg status = Cg::interior;
  double model = 0;  // g^T s + s^T H s / 2
  double norm = 0;   // ||s||_M
  int iterations = 0;
};

// Steihaug-Toint truncated CG for min g^T s + s^T H s / 2 subject to ||s||_M <= delta, M the
// preconditioner (positive definite), from s = 0 until the residual is below eta |g|. The
// M-norms of the iterates follow from recurrences (Conn, Gould & Toint, Trust-Region Methods,
// 2000, Sec. 7.5.1), so M itself is never applied, only M^-1. A non-finite delta is set to
// ||M^-1 g||_M, the length of the preconditioned Newton step.
Steihaug steihaug(const core::Hessian& H, const Eigen::VectorXd& g, const HessianFactor& M,
                  double& delta, double eta, int max_iterations) {
  Steihaug out;
  out.s.setZero(g.size());
  Eigen::VectorXd r = g, z = M.solve(r), p = -z, Hp;
  double rz = r.dot(z);
  if (!(rz > 0)) {
    out.status = Cg::bad_preconditioner;
    return out;
  }
  if (!std::isfinite(delta)) delta = std::sqrt(rz);
  double sMs = 0, sMp = 0, pMp = rz;
  const double stop = eta * g.norm();
  // The step to the boundary from s along p: the positive root of ||s + t p||_M = delta.
  auto to_boundary = [&](double kappa) {
    const double t =
        (-sMp + std::sqrt(std::max(0.0, sMp * sMp + pMp * (delta * delta - sMs)))) / pMp;
    out.s += t * p;
    out.model += -t * rz + 0.5 * t * t * kappa;
    out.norm = delta;
  };
  for (out.iterations = 0; out.iterations < max_iterations; ++out.iterations) {
    Hp = H.apply(p);
    const double kappa = p.dot(Hp);
    if (!(kappa > 0)) {
      ++out.iterations;
      to_boundary(kappa);
      out.status = Cg::negative_curvature;
      return out;
    }
    const double alpha = rz / kappa;
    if (sMs + 2 * alpha * sMp + alpha * alpha * pMp >= delta * delta) {
      ++out.iterations;
      to_boundary(kappa);
      out.status = Cg::boundary;
      return out;
    }
    out.s += alpha * p;
    out.model -= 0.5 * alpha * rz;
    sMs += 2 * alpha * sMp + alpha * alpha * pMp;
    r += alpha * Hp;
    if (r.norm() <= stop) {
      ++out.iterations;
      out.norm = std::sqrt(sMs);
      out.status = Cg::interior;
      return out;
    }
    z = M.solve(r);
    const double rz_new = r.dot(z);
    if (!(rz_new > 0)) {
      out.status = Cg::bad_preconditioner;
      return out;
    }
    const double beta = rz_new / rz;
    sMp = beta * (sMp + alpha * pMp);
    pMp = rz_new + beta * beta * pMp;
    p = -z + beta * p;
    rz = rz_new;
  }
  out.norm = std::sqrt(sMs);
  out.status = Cg::max_iterations;
  return out;
}

const char* to_string(Cg c) {
  switch (c) {
    case Cg::interior:
      return "interior";
    case Cg::boundary:
      return "boundary";
    case Cg::negative_curvature:
      return "negative curvature";
    case Cg::max_iterations:
      return "CG limit";
    case Cg::bad_preconditioner:
      return "bad preconditioner";
  }
  return "?";
}

enum class Pcg { converged, max_iterations, negative_curvature };

// Preconditioned conjugate gradients for (H + shift I) d = -g, from d = 0, until the residual
// is below eta |g|. Stops at negative curvature (returning the last iterate, a descent
// direction if there was one step).
Pcg pcg(const core::Hessian& H, double shift, const Eigen::VectorXd& g, const HessianFactor& M,
        double eta, int max_iterations, Eigen::VectorXd& d, int& iterations) {
  d.setZero(g.size());
  Eigen::VectorXd r = -g, z = M.solve(r), p = z, Ap;
  double rz = r.dot(z);
  const double stop = eta * g.norm();
  for (iterations = 0; iterations < max_iterations; ++iterations) {
    Ap = H.apply(p) + shift * p;
    const double pAp = p.dot(Ap);
    if (!(pAp > 0)) return Pcg::negative_curvature;
    const double a = rz / pAp;
    d += a * p;
    r -= a * Ap;
    if (r.norm() <= stop) {
      ++iterations;
      return Pcg::converged;
    }
    z = M.solve(r);
    const double rz_new = r.dot(z);
    p = z + (rz_new / rz) * p;
    rz = rz_new;
  }
  return Pcg::max_iterations;
}

}  // namespace

Newton::Newton(NewtonOptions options) : options_(std::move(options)), factor_(new Factor) {}
Newton::~Newton() = default;

Newton::Preconditioner Newton::preconditioner() const {
  if (!factor_->hf.valid()) return {};
  return {factor_->at, factor_->hf.shift(), factor_->kind, factor_->hf.positive_part_only()};
}

HessianFactor& Newton::factor_at(const Eigen::VectorXd& x) {
  factor_->at = x;
  factor_->kind = core::HessianKind::exact;
  return factor_->hf;
}

const HessianFactor* Newton::certified_factor(const Eigen::VectorXd& x) const {
  const HessianFactor& f = factor_->hf;
  const bool exact = factor_->kind == core::HessianKind::exact && !f.positive_part_only();
  return f.valid() && exact && f.rigid_modes() > 0 && factor_->at.size() == x.size() &&
                 factor_->at == x
             ? &f
             : nullptr;
}

void Newton::restore(const Problem& problem, const Preconditioner& p) {
  factor_->hf.invalidate();
  if (p.at.size() == 0) return;
  if (p.at.size() != problem.dimension())
    throw Error("Newton::restore: a preconditioner of " + std::to_string(p.at.size()) +
                " coordinates for a problem of " + std::to_string(problem.dimension()));
  core::Hessian H;
  if (!problem.hessian(p.at, H, p.kind) ||
      !factor_->factorize(H, p.shift, p.kind, p.at, p.positive_part))
    throw Error("Newton::restore: the saved preconditioner cannot be factorized again");
}

Report Newton::minimize(const Problem& problem, Eigen::VectorXd& x) {
  Run run(problem, options_, *factor_, x);
  run.f = problem.value(x, &run.g);
  run.r.evaluations = 1;
  if (!std::isfinite(run.f))
    return run.finish(StopReason::infeasible_start, "the start is outside the energy's domain: " +
                                                        problem.describe_infeasibility(x));
  run.g0 = run.g.norm();
  return options_.globalization == Globalization::trust_region ? run.trust_region()
                                                               : run.levenberg_marquardt();
}

// Trust-region Newton (newton.hpp): one Steihaug-Toint CG per trial step; a trial step that
// the energy does not confirm is first backtracked along itself (evaluations only), and if that
// fails too, the region shrinks and CG runs again from the same iterate (same H, same factor).
Report Newton::Run::trust_region() {
  const core::HessianKind op_kind =
      o.hessian == HessianChoice::convex ? core::HessianKind::convex : core::HessianKind::exact;
  double delta = std::numeric_limits<double>::infinity();
  bool assembled = false;  // H is the Hessian at x
  int stalled = 0;         // consecutive trial steps of rounding size
  // A positive-definite preconditioner at x: the exact Hessian (the positive part of its
  // low-rank term) with the floor shift, then with shifts of 1e-6, 1e-4 and 1e-2 of its mean
  // diagonal, then the convex approximation.
  auto refresh = [&]() {
    if (op_kind == core::HessianKind::exact) {
      if (factor_once(H, o.shift_floor, core::HessianKind::exact, true)) return true;
      for (int k = 0; k < o.preconditioner_shifts; ++k)
        if (factor_once(H, std::pow(10.0, -6 + 2 * k), core::HessianKind::exact, true)) return true;
      if (o.hessian == HessianChoice::exact) return false;
      if (!assemble(Hc, core::HessianKind::convex)) return false;
    }
    const core::Hessian& M = op_kind == core::HessianKind::exact ? Hc : H;
    for (double rel = o.shift_floor; rel <= 1e6; rel = std::max(100 * rel, 1e-5))
      if (factor_once(M, rel, core::HessianKind::convex, true)) return true;
    return false;
  };
  for (;;) {
    const Checks checks = check();
    if (checks.stop) return *checks.stop;
    const Residual& res = checks.res;
    const bool residual_ok = checks.residual_ok;
    if (!assembled && !(assembled = assemble(H, op_kind)))
      return finish(StopReason::solver_failure, "the Hessian is undefined at a feasible point");

    // The trial step: truncated CG in the current region, preconditioned by the factor in
    // hand; refactorized at x when that factor is missing, stale (CG needs too many
    // iterations) or unusable.
    const double eta = std::min(0.1, std::sqrt(g.norm() / g0));
    Steihaug st;
    for (int attempt = 0;; ++attempt) {
      bool fresh = false;
      if (!F.usable(H.sparse.rows())) {
        if (!refresh())
          return finish(StopReason::solver_failure, "no positive-definite preconditioner");
        fresh = true;
      }
      const auto t0 = Clock::now();
      st = steihaug(H, g, F.hf, delta, eta, o.max_pcg_iterations);
      r.pcg_iterations += st.iterations;
      r.time.solve += since(t0);
      const bool redo =
          st.status == Cg::bad_preconditioner || (st.status == Cg::max_iterations && !fresh);
      if (!redo || attempt >= 2) break;
      F.hf.invalidate();
    }
    if (st.status == Cg::bad_preconditioner)
      return finish(StopReason::solver_failure, "the preconditioner is not positive definite");
    // At an iterate whose step is the (inexact) Newton correction, the decrement and the error
    // estimates decide whether it is accurate enough. If so, the correction is still taken
    // (below) when the energy accepts it: it costs one evaluation and squares the error, and the
    // certified ending then estimates the error of the state it gets.
    const bool accurate = residual_ok && st.status == Cg::interior &&
                          op_kind == core::HessianKind::exact && correction_ok(st.s);
    if (F.kind == core::HessianKind::convex) ++r.convex_steps;

    // The step along s: at most `boundary_fraction` of the way to the domain's boundary, then
    // halved (up to `backtracks` times) while the energy falls short of a tenth of the model's
    // decrease. The model along the ray is t g.s + t^2 s.Hs / 2.
    const auto t0 = Clock::now();
    const double gs = g.dot(st.s), sHs = 2 * (st.model - gs);
    const double tmax = problem.max_step(x, st.s);
    double t = tmax * o.boundary_fraction >= 1.0 ? 1.0 : o.boundary_fraction * tmax;
    const double noise = 1e-12 * std::abs(f);
    double fn = 0, rho = -1;
    bool accepted = false;
    for (int k = 0; k <= o.backtracks; ++k, t *= 0.5) {
      xn = x + t * st.s;
      fn = problem.value(xn, &gn);
      ++r.evaluations;
      // Near rounding level the energy difference loses its digits to cancellation; the
      // trapezoid rule on the gradients, (g + g_new).(t s) / 2, exact for a quadratic, has no
      // cancellation and keeps the ratio meaningful there (soft modes at small residuals).
      double df = fn - f;
      if (std::isfinite(fn) && std::abs(df) <= 1e3 * noise) df = 0.5 * t * (gs + gn.dot(st.s));
      rho = std::isfinite(fn) ? df / (t * gs + 0.5 * t * t * sHs) : -1.0;
      // At rounding level the energy cannot tell steps apart; the residual can.
      accepted =
          std::isfinite(fn) && (rho >= 0.1 || (fn - f <= noise && residual(gn).rms < res.rms));
      if (accepted) break;
    }
    if (!accepted) {
      t *= 2;  // the loop's last decrement
      accepted = std::isfinite(fn) && rho >= 1e-4;
    }
    double step = t;
    if (!accurate && accepted && st.status == Cg::interior && t == 1.0 && rho > 0.75 &&
        tmax * o.boundary_fraction > 2.0)
      extrapolate(st.s, fn, step);
    r.time.line_search += since(t0);

    // The region: shrinks after a poor or refused step; after a shortened one, the length that
    // worked sets it; grows after a good full one on the boundary.
    const double taken = t * st.norm;  // ||t s||_M
    if (!accepted || rho < 0.25)
      delta = 0.25 * taken;
    else if (t < 1.0)
      delta = rho > 0.75 ? 2 * taken : taken;
    else if (rho > 0.75 && st.status != Cg::interior)
      delta = o.radius_growth * delta;
    stalled = (t * st.s.norm() <= 1e-13 * (x.norm() + 1)) ? stalled + 1 : 0;
    // Five steps of rounding size in a row: the region has shrunk onto a wall of the domain (a
    // link at Lmax, a plaquette of nearly zero area) that cuts every step it proposes. The
    // Levenberg-Marquardt iteration, whose shifted and convex steps need no region, goes on from
    // here (it stops itself, saying so, if the wall blocks it too).
    if (stalled >= 5) {
      progress(0, "stalled on a wall: Levenberg-Marquardt from here", delta);
      F.hf.invalidate();
      return levenberg_marquardt();
    }
    if (accurate) {
      if (accepted) accept(fn);
      return finish_converged(StopReason::accuracy);
    }
    if (!accepted) continue;
    const double df = f - fn;
    accept(fn);
    assembled = false;
    progress(step, to_string(st.status), delta);
    if (tol.energy_rel > 0 && std::abs(df) <= tol.energy_rel * std::abs(f))
      return finish(StopReason::energy_change, "converged: relative energy change below tolerance");
  }
}

// Levenberg-Marquardt Newton (newton.hpp) with a feasible backtracking line search.
Report Newton::Run::levenberg_marquardt() {
  double lm = o.shift_floor;  // relative to the operator's mean diagonal entry
  int stalled = 0;            // consecutive steps at rounding level
  const core::HessianKind op_kind =
      o.hessian == HessianChoice::convex ? core::HessianKind::convex : core::HessianKind::exact;
  // Factorizes the operator H + lm I at x, raising lm (x100, from 1e-5) until it is positive
  // definite; for the exact Hessian only up to max_exact_shift (false beyond, unless the exact
  // Hessian is all there is to use).
  auto factor_operator = [&]() {
    for (;;) {
      if (factor_once(H, lm, op_kind, false)) return true;
      const bool capped = op_kind == core::HessianKind::exact && o.hessian != HessianChoice::exact;
      if (capped && lm >= o.max_exact_shift) return false;
      if ((lm = std::max(100 * lm, 1e-5)) > 1e6) return false;
    }
  };
  // The Newton step of the convex approximation at x: its own factorization and one solve.
  auto convex_direction = [&](Eigen::VectorXd& d) {
    if (!assemble(Hc, core::HessianKind::convex)) return false;
    for (double rel = o.shift_floor; !factor_once(Hc, rel, core::HessianKind::convex, false);
         rel = std::max(100 * rel, 1e-5))
      if (rel > 1e6) return false;
    d = -F.hf.solve(g);
    return d.allFinite() && g.dot(d) < 0;
  };
  for (;;) {
    const Checks checks = check();
    if (checks.stop) return *checks.stop;
    const Residual& res = checks.res;
    const bool residual_ok = checks.residual_ok;

    // Search direction: CG on H + lm I, preconditioned by the factorization of that matrix at an
    // earlier iterate, refreshed when CG needs too many iterations (inexact Newton: CG stops at
    // eta |g|, eta = min(0.1, sqrt(|g|/|g0|))).
    if (!assemble(H, op_kind))
      return finish(StopReason::solver_failure, "the Hessian is undefined at a feasible point");
    const double eta = std::min(0.1, std::sqrt(g.norm() / g0));
    Eigen::VectorXd d;
    bool fresh = false, convex_step = op_kind == core::HessianKind::convex, exact_solve = false;
    for (int attempt = 0;; ++attempt) {
      if (attempt > 12) return finish(StopReason::solver_failure, "no usable Newton direction");
      if (!F.usable(H.sparse.rows()) || F.kind != op_kind) {
        if (!factor_operator()) {
          F.hf.invalidate();
          if (!convex_direction(d))
            return finish(StopReason::solver_failure,
                          "no descent direction, even from the convex Hessian");
          F.hf.invalidate();  // the convex factor does not precondition the exact operator
          convex_step = true;
          lm = o.shift_floor;
          break;
        }
        fresh = true;
      }
      const auto t0 = Clock::now();
      int its = 0;
      const Pcg status = pcg(H, lm * mean_diag(H), g, F.hf, eta, o.max_pcg_iterations, d, its);
      r.pcg_iterations += its;
      r.time.solve += since(t0);
      const bool descent = its > 0 && d.allFinite() && g.dot(d) < 0;
      if (status == Pcg::converged && descent) {
        exact_solve = lm <= o.shift_floor;
        break;
      }
      if (status == Pcg::negative_curvature || fresh) {
        // H + lm I is indefinite here, or a fresh factor left CG short: more shift. A factor at
        // the present shift would fail or repeat itself, so raise it before refactorizing.
        if (status != Pcg::negative_curvature && descent) break;
        F.hf.invalidate();
        lm = std::max(100 * lm, 1e-5);
        continue;
      }
      F.hf.invalidate();  // a stale preconditioner: refactorize at this iterate
    }
    if (convex_step) ++r.convex_steps;
    const char* note = convex_step ? "convex" : "exact";
    if (residual_ok && exact_solve && !convex_step && correction_ok(d))
      return finish_converged(StopReason::accuracy);

    // Feasible backtracking line search.
    auto t0 = Clock::now();
    const double gd = g.dot(d);
    const double amax = problem.max_step(x, d);
    double alpha = amax > 1.0 ? 1.0 : 0.9 * amax;
    double fn = 0;
    bool accepted = false;
    for (int k = 0; k <= o.max_backtracks; ++k) {
      xn = x + alpha * d;
      fn = problem.value(xn, &gn);
      ++r.evaluations;
      if (std::isfinite(fn)) {
        if (fn <= f + o.armijo * alpha * gd) {
          accepted = true;
          break;
        }
        // At rounding level the energy cannot tell steps apart; the residual can.
        const double noise = 1e-12 * std::abs(f);
        if (fn - f <= noise && residual(gn).rms < res.rms) {
          accepted = true;
          break;
        }
        // Minimizer of the quadratic through f, gd and fn, kept within [0.1, 0.5] alpha.
        const double a = -gd * alpha * alpha / (2.0 * (fn - f - gd * alpha));
        alpha = std::clamp(a, 0.1 * alpha, 0.5 * alpha);
      } else {
        alpha *= 0.25;  // outside the domain: back off
      }
    }
    if (accepted && alpha == 1.0 && amax > 2.0) extrapolate(d, fn, alpha);
    r.time.line_search += since(t0);
    if (!accepted)
      return finish(StopReason::line_search,
                    "the line search found no lower energy along the Newton direction");
    const double df = f - fn;
    // Steps at rounding level (the domain's boundary, e.g. a plaquette of nearly zero area,
    // blocks the direction) change nothing: stop after a few instead of spinning to the limit.
    stalled = (alpha * d.norm() <= 1e-13 * (x.norm() + 1)) ? stalled + 1 : 0;
    accept(fn);
    if (stalled >= 5)
      return finish(StopReason::line_search,
                    "no progress: 5 Newton steps in a row moved the vertices by rounding only; "
                    "the boundary of the energy's domain (a link at Lmax, a plaquette of nearly "
                    "zero area) blocks the direction");
    lm = std::max(o.shift_floor, 0.1 * lm);
    progress(alpha, note, lm);
    if (tol.energy_rel > 0 && std::abs(df) <= tol.energy_rel * std::abs(f))
      return finish(StopReason::energy_change, "converged: relative energy change below tolerance");
  }
}

}  // namespace erythro::minimizers
