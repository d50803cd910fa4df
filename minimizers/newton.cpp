#include "minimizers/newton.hpp"

#include <Eigen/CholmodSupport>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "mesh/error.hpp"

namespace erythro::minimizers {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
}  // namespace

struct Newton::Factor {
  Factor() { llt.cholmod().print = 0; }  // failures are handled, not printed
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Upper> llt;
  Eigen::Index rows = -1, nnz = -1;
  std::vector<int> outer;  // the analysed pattern (column pointers), to detect a change
  // The factorized matrix is S + shift I + U C U^T of some earlier iterate: with Z = S^-1 U and
  // M = I + C U^T Z, its inverse applies as y - Z M^-1 C U^T y, y = S^-1 r (Woodbury).
  Eigen::MatrixXd U, C, Z;
  Eigen::PartialPivLU<Eigen::MatrixXd> M;
  bool valid = false;
  core::HessianKind kind = core::HessianKind::exact;
  double shift = 0;
  Eigen::VectorXd at;  // the iterate whose Hessian this is (Newton::preconditioner)

  bool analysed(const Eigen::SparseMatrix<double>& S) const {
    return S.rows() == rows && S.nonZeros() == nnz &&
           std::equal(outer.begin(), outer.end(), S.outerIndexPtr());
  }
  // Factorizes H + shift I; false if it is not positive definite.
  bool factorize(const core::Hessian& H, double shift_abs, core::HessianKind k) {
    if (!analysed(H.sparse)) {
      llt.analyzePattern(H.sparse);
      rows = H.sparse.rows();
      nnz = H.sparse.nonZeros();
      outer.assign(H.sparse.outerIndexPtr(), H.sparse.outerIndexPtr() + H.sparse.outerSize() + 1);
    }
    llt.setShift(shift_abs);
    llt.factorize(H.sparse);
    valid = llt.info() == Eigen::Success;
    if (!valid) return false;
    kind = k;
    shift = shift_abs;
    U = H.U;
    C = H.C;
    if (U.cols() > 0) {
      Z = llt.solve(U);
      M.compute(Eigen::MatrixXd::Identity(U.cols(), U.cols()) + C * (U.transpose() * Z));
    }
    return true;
  }
  Eigen::VectorXd apply_inverse(const Eigen::VectorXd& r) const {
    Eigen::VectorXd y = llt.solve(r);
    if (U.cols() > 0) y -= Z * M.solve(C * (U.transpose() * y));
    return y;
  }
};

namespace {

enum class Pcg { converged, max_iterations, negative_curvature };

// Preconditioned conjugate gradients for (H + shift I) d = -g, from d = 0, until the residual
// is below eta |g|. Stops at negative curvature (returning the last iterate, a descent
// direction if there was one step).
template <class Precond>
Pcg pcg(const core::Hessian& H, double shift, const Eigen::VectorXd& g, const Precond& precond,
        double eta, int max_iterations, Eigen::VectorXd& d, int& iterations) {
  d.setZero(g.size());
  Eigen::VectorXd r = -g, z = precond(r), p = z, Ap;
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
    z = precond(r);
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
  if (!factor_->valid) return {};
  return {factor_->at, factor_->shift, factor_->kind};
}

void Newton::restore(const Problem& problem, const Preconditioner& p) {
  factor_->valid = false;
  if (p.at.size() == 0) return;
  if (p.at.size() != problem.dimension())
    throw Error("Newton::restore: a preconditioner of " + std::to_string(p.at.size()) +
                " coordinates for a problem of " + std::to_string(problem.dimension()));
  core::Hessian H;
  if (!problem.hessian(p.at, H, p.kind) || !factor_->factorize(H, p.shift, p.kind))
    throw Error("Newton::restore: the saved preconditioner cannot be factorized again");
  factor_->at = p.at;
}

Report Newton::minimize(const Problem& problem, Eigen::VectorXd& x) {
  const auto t_start = Clock::now();
  const NewtonOptions& o = options_;
  const Tolerances& tol = o.tolerances;
  Report r;
  r.solver = "newton";
  Eigen::VectorXd g, gn, xn;
  double f = problem.value(x, &g);
  r.evaluations = 1;
  auto finish = [&](StopReason why, std::string message) {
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
  };
  if (!std::isfinite(f))
    return finish(StopReason::infeasible_start,
                  "the start is outside the energy's domain: " + problem.describe_infeasibility(x));

  Factor& F = *factor_;
  core::Hessian H, Hp;  // the CG operator, and the matrix being factorized
  // Levenberg-Marquardt shift of the operator, relative to its mean diagonal entry.
  double lm = o.shift_floor;
  const double g0 = g.norm();
  char buf[256];
  int stalled = 0;  // consecutive steps at rounding level
  const core::HessianKind op_kind =
      o.hessian == HessianChoice::convex ? core::HessianKind::convex : core::HessianKind::exact;
  auto mean_diag = [](const core::Hessian& M) {
    const double m = M.sparse.diagonal().cwiseAbs().mean();
    return m > 0 ? m : 1.0;
  };
  auto assemble = [&](core::Hessian& M, core::HessianKind k) {
    const auto t0 = Clock::now();
    const bool ok = problem.hessian(x, M, k);
    r.time.assembly += since(t0);
    return ok;
  };
  auto factor_once = [&](const core::Hessian& M, double rel, core::HessianKind k) {
    const auto t0 = Clock::now();
    const bool ok = F.factorize(M, rel * mean_diag(M), k);
    if (ok) F.at = x;  // M is the Hessian at x
    ++r.factorizations;
    r.time.factorization += since(t0);
    return ok;
  };
  // Factorizes the operator H + lm I at x, raising lm (x100, from 1e-5) until it is positive
  // definite; for the exact Hessian only up to max_exact_shift (false beyond, unless the exact
  // Hessian is all there is to use).
  auto factor_operator = [&]() {
    for (;;) {
      if (factor_once(H, lm, op_kind)) return true;
      const bool capped = op_kind == core::HessianKind::exact && o.hessian != HessianChoice::exact;
      if (capped && lm >= o.max_exact_shift) return false;
      if ((lm = std::max(100 * lm, 1e-5)) > 1e6) return false;
    }
  };
  // The Newton step of the convex approximation at x: its own factorization and one solve.
  auto convex_direction = [&](Eigen::VectorXd& d) {
    if (!assemble(Hp, core::HessianKind::convex)) return false;
    for (double rel = o.shift_floor; !factor_once(Hp, rel, core::HessianKind::convex);
         rel = std::max(100 * rel, 1e-5))
      if (rel > 1e6) return false;
    d = -F.apply_inverse(g);
    return d.allFinite() && g.dot(d) < 0;
  };
  for (;;) {
    const Residual res = residual(g);
    if (res.rms <= tol.residual_rms_pN && res.max <= tol.residual_max_pN) {
      std::snprintf(buf, sizeof buf, "converged: force residual %.3g pN RMS, %.3g pN max", res.rms,
                    res.max);
      return finish(StopReason::residual, buf);
    }
    if (r.iterations >= tol.max_iterations)
      return finish(StopReason::max_iterations, "stopped after the maximum number of iterations");
    if (since(t_start) > tol.max_wall_s)
      return finish(StopReason::time_limit, "stopped at the time limit");

    // Search direction: CG on H + lm I, preconditioned by the factorization of that matrix at an
    // earlier iterate, refreshed when CG needs too many iterations (inexact Newton: CG stops at
    // eta |g|, eta = min(0.1, sqrt(|g|/|g0|))). Where the exact Hessian has negative curvature
    // (saddle regions, compressed links) lm grows, Levenberg-Marquardt style, which keeps the
    // curvature information; past max_exact_shift the step is the convex Newton step instead.
    if (!assemble(H, op_kind))
      return finish(StopReason::solver_failure, "the Hessian is undefined at a feasible point");
    const double eta = std::min(0.1, std::sqrt(g.norm() / g0));
    Eigen::VectorXd d;
    bool fresh = false, convex_step = op_kind == core::HessianKind::convex;
    for (int attempt = 0;; ++attempt) {
      if (attempt > 12) return finish(StopReason::solver_failure, "no usable Newton direction");
      if (!F.valid || F.rows != H.sparse.rows()) {
        if (!factor_operator()) {
          F.valid = false;
          if (!convex_direction(d))
            return finish(StopReason::solver_failure,
                          "no descent direction, even from the convex Hessian");
          F.valid = false;  // the convex factor does not precondition the exact operator
          convex_step = true;
          lm = o.shift_floor;
          break;
        }
        fresh = true;
      }
      const auto t0 = Clock::now();
      int its = 0;
      const Pcg status = pcg(
          H, lm * mean_diag(H), g, [&](const Eigen::VectorXd& v) { return F.apply_inverse(v); },
          eta, o.max_pcg_iterations, d, its);
      r.pcg_iterations += its;
      r.time.solve += since(t0);
      const bool descent = its > 0 && d.allFinite() && g.dot(d) < 0;
      if (status == Pcg::converged && descent) break;
      if (status == Pcg::negative_curvature || fresh) {
        // H + lm I is indefinite here, or a fresh factor left CG short: more shift. A factor at
        // the present shift would fail or repeat itself, so raise it before refactorizing.
        if (status != Pcg::negative_curvature && descent) break;
        F.valid = false;
        lm = std::max(100 * lm, 1e-5);
        continue;
      }
      F.valid = false;  // a stale preconditioner: refactorize at this iterate
    }
    if (convex_step) ++r.convex_steps;
    const char* note = convex_step ? "convex" : "exact";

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
    // A full step that the energy would have let go further (the 1/A and 1/(1 - x) walls of
    // Eqs. 7 and 9 make Newton steps short near slivers): try twice as far, keep the lower.
    // Only where the energy tells the steps apart, not at rounding level.
    const double noise = 1e-12 * std::abs(f);
    if (accepted && alpha == 1.0 && amax > 2.0 && fn < f - noise) {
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
    r.time.line_search += since(t0);
    if (!accepted)
      return finish(StopReason::line_search,
                    "the line search found no lower energy along the Newton direction");
    const double df = f - fn;
    // Steps at rounding level (the domain's boundary, e.g. a plaquette of nearly zero area,
    // blocks the direction) change nothing: stop after a few instead of spinning to the limit.
    stalled = (alpha * d.norm() <= 1e-13 * (x.norm() + 1)) ? stalled + 1 : 0;
    if (stalled >= 5) {
      x.swap(xn);
      g.swap(gn);
      f = fn;
      ++r.iterations;
      return finish(StopReason::line_search,
                    "no progress: 5 Newton steps in a row moved the vertices by rounding only; "
                    "the boundary of the energy's domain (a link at Lmax, a plaquette of nearly "
                    "zero area) blocks the direction");
    }
    x.swap(xn);
    g.swap(gn);
    f = fn;
    ++r.iterations;
    lm = std::max(o.shift_floor, 0.1 * lm);
    if (o.progress) {
      const Residual rn = residual(g);
      o.progress({r.iterations, f, rn.rms, rn.max, alpha, since(t_start), note, r.factorizations,
                  r.pcg_iterations, lm});
    }
    if (tol.energy_rel > 0 && std::abs(df) <= tol.energy_rel * std::abs(f))
      return finish(StopReason::energy_change, "converged: relative energy change below tolerance");
  }
}

}  // namespace erythro::minimizers
