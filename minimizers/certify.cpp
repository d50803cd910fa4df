#include "minimizers/certify.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "base/error.hpp"
#include "base/format.hpp"
#include "core/units.hpp"
#include "minimizers/hessian_factor.hpp"

namespace erythro::minimizers {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The RMS distance of the junctions from their centroid (nm).
double rms_radius(const Eigen::VectorXd& x) {
  const Eigen::Index nv = x.size() / 3;
  const Eigen::Map<const Eigen::Matrix3Xd> p(x.data(), 3, nv);
  const Eigen::Vector3d c = p.rowwise().mean();
  return std::sqrt((p.colwise() - c).squaredNorm() / static_cast<double>(nv));
}

}  // namespace

Eigen::VectorXd projected_cg(const core::Hessian& H, const Eigen::MatrixXd& Q, double shift,
                             const HessianFactor& factor, const Eigen::VectorXd& b) {
  auto project = [&](Eigen::VectorXd v) {
    if (Q.cols() > 0) v -= Q * (Q.transpose() * v);
    return v;
  };
  Eigen::VectorXd y = Eigen::VectorXd::Zero(b.size()), r = project(b),
                  z = factor.solve_projected(r);
  Eigen::VectorXd p = z;
  double rz = r.dot(z);
  const double stop = 1e-10 * r.norm();
  for (int k = 0; k < 500 && r.norm() > stop; ++k) {
    const Eigen::VectorXd Ap = project(H.apply(p)) + shift * p;
    const double pAp = p.dot(Ap);
    if (!(pAp > 0)) break;
    const double a = rz / pAp;
    y += a * p;
    r -= a * Ap;
    z = factor.solve_projected(r);
    const double rz_new = r.dot(z);
    p = z + (rz_new / rz) * p;
    rz = rz_new;
  }
  return y;
}

double curvature_threshold(const Eigen::VectorXd& x, double thermal_kBT) {
  const double n = static_cast<double>(x.size() / 3), l = rms_radius(x);
  return 2 * thermal_kBT * core::units::kBT / (n * l * l);
}

Certificate certify(const Problem& problem, const Eigen::VectorXd& x, const Eigen::VectorXd& g,
                    const CertifyOptions& o, HessianFactor* factor) {
  const auto t0 = Clock::now();
  Certificate c;
  c.threshold = curvature_threshold(x, o.thermal_kBT);
  auto done = [&](Minimum m, std::string note) {
    c.minimum = m;
    c.note = std::move(note);
    c.wall_s = since(t0);
    return c;
  };
  core::Hessian H;
  if (!problem.hessian(x, H, core::HessianKind::exact))
    return done(Minimum::unverified, "the Hessian is undefined at this state");
  if (!Eigen::Map<const Eigen::VectorXd>(H.sparse.valuePtr(), H.sparse.nonZeros()).allFinite() ||
      !H.U.allFinite() || !H.C.allFinite())
    return done(Minimum::unverified, "the Hessian is not finite at this state");
  const Eigen::MatrixXd Q = free_rigid_modes(problem, x, o.rigid);
  c.rigid_modes = static_cast<int>(Q.cols());

  // The inertia of P H P + shift I, at the smallest shift >= tau that S + shift I admits.
  HessianFactor local;
  HessianFactor& F = factor ? *factor : local;
  const int factorizations_before = F.factorizations();
  const double cap = 1e3 * std::max(H.sparse.diagonal().cwiseAbs().mean(), c.threshold);
  // S + shift I is not positive definite below -bound: start above it.
  const double bound = sparse_curvature_bound(H, Q);
  double shift = bound < -0.5 * c.threshold ? std::max(c.threshold, -4 * bound) : c.threshold;
  bool factored = false;
  for (; shift <= cap; shift *= 100)
    if ((factored = F.factorize(H, shift, Q))) break;
  c.factorizations = F.factorizations() - factorizations_before;
  if (!factored)
    return done(Minimum::unverified, "no shift up to " + format_number(cap, 3) +
                                         " pN/nm makes the shifted Hessian factorizable");
  c.shift = shift;
  StabilityOptions so;
  so.rigid = o.rigid;
  so.ncv = o.lanczos_ncv;
  so.tolerance = o.lanczos_tolerance;
  const int negative = F.negative_eigenvalues();
  if (negative > 0) {
    // Below -shift <= -tau: a saddle for certain. Its lowest mode, for the way down.
    try {
      const Eigenpairs e = lowest_eigenpairs(problem, x, 1, so);
      c.factorizations += e.factorizations;
      c.lowest_eigenvalue = e.values[0];
      c.eigenvalue_residual = e.residuals[0];
      c.mode = e.vectors.col(0);
    } catch (const Error&) {
    }
    return done(Minimum::saddle, std::to_string(negative) + " eigenvalue(s) below -" +
                                     format_number(shift, 3) +
                                     " pN/nm (inertia of the shifted Hessian)");
  }
  // Every eigenvalue is above -shift; the lowest, by Lanczos around -shift.
  try {
    const Eigenpairs e = lanczos_lowest(H, F, Q, 1, so);
    c.lowest_eigenvalue = e.values[0];
    c.mode = e.vectors.col(0);
    // The residual of the pair for P H P (H's own leaks along the rigid modes where H Q != 0).
    Eigen::VectorXd Hv = H.apply(c.mode);
    Hv -= Q * (Q.transpose() * Hv);
    c.eigenvalue_residual = (Hv - c.lowest_eigenvalue * c.mode).norm();
  } catch (const Error& err) {
    if (shift > c.threshold) return done(Minimum::unverified, err.what());
  }
  std::string note;
  if (shift == c.threshold) {
    note = "inertia: no non-rigid eigenvalue below -" + format_number(c.threshold, 3) + " pN/nm";
    c.correction = -F.solve_projected(g);
  } else {
    // A Rayleigh quotient below -tau proves a saddle (v^T P H P v >= lambda_min for any unit v);
    // above it, Lanczos, which converges first to the eigenvalues nearest -shift, found none
    // between -shift and -tau.
    if (c.lowest_eigenvalue < -c.threshold)
      return done(Minimum::saddle, "Lanczos: lowest non-rigid eigenvalue " +
                                       format_number(c.lowest_eigenvalue, 3) + " pN/nm below -" +
                                       format_number(c.threshold, 3));
    note = "Lanczos: lowest non-rigid eigenvalue " + format_number(c.lowest_eigenvalue, 3) +
           " pN/nm (S + tau I is not positive definite; the inertia bounds the spectrum by -" +
           format_number(shift, 3) + " only)";
    c.correction = -projected_cg(H, Q, c.threshold, F, g);
  }
  return done(Minimum::verified, note);
}

namespace {

// Leaves a saddle along its lowest mode v (curvature lambda < 0): the RMS junction displacement
// starts at escape_fraction of the cell's size (a quarter of the way to the domain's boundary
// at most), both signs are tried, and the step is quartered until the lower of the two beats
// the quadratic model's half, E(x + a v) <= E(x) - |lambda| a^2 / 4. False if it never does.
bool escape(const Problem& problem, Eigen::VectorXd& x, const Eigen::VectorXd& v, double lambda,
            const CertifyOptions& o, Report& r) {
  Eigen::VectorXd g;
  const double f = problem.value(x, &g);
  ++r.evaluations;
  const double n = static_cast<double>(x.size() / 3);
  double a = o.escape_fraction * rms_radius(x) * std::sqrt(n);
  for (double sign : {1.0, -1.0}) a = std::min(a, 0.25 * problem.max_step(x, sign * v));
  const double noise = 1e-12 * std::abs(f);
  for (int k = 0; k < 40; ++k, a *= 0.25) {
    double best = f;
    Eigen::VectorXd best_x;
    for (double sign : {1.0, -1.0}) {
      Eigen::VectorXd xt = x + (sign * a) * v;
      const double ft = problem.value(xt, nullptr);
      ++r.evaluations;
      if (ft < best) best = ft, best_x = std::move(xt);
    }
    if (best_x.size() > 0 && best <= f - std::max(0.25 * std::abs(lambda) * a * a, noise)) {
      x = std::move(best_x);
      return true;
    }
  }
  return false;
}

void add_counts(Report& total, const Report& r) {
  total.iterations += r.iterations;
  total.evaluations += r.evaluations;
  total.factorizations += r.factorizations;
  total.pcg_iterations += r.pcg_iterations;
  total.convex_steps += r.convex_steps;
  total.time.assembly += r.time.assembly;
  total.time.factorization += r.time.factorization;
  total.time.solve += r.time.solve;
  total.time.line_search += r.time.line_search;
  total.time.evaluation += r.time.evaluation;
}

// The largest ratio of an estimate to what the accuracy allows (> 1: not met).
double worst_ratio(const Tolerances& tol, const std::vector<Estimate>& estimates,
                   double decrement_pN_nm) {
  double w = 0;
  if (tol.decrement_kBT > 0)
    w = std::max(w, decrement_pN_nm / (tol.decrement_kBT * core::units::kBT));
  if (tol.goal && tol.accuracy_rel > 0)
    for (const Estimate& e : estimates)
      w = std::max(w,
                   std::abs(e.error) / (tol.accuracy_rel * std::max(std::abs(e.value), e.scale)));
  return w;
}

}  // namespace

Report minimize_certified(const Problem& problem, Eigen::VectorXd& x, const Minimizer& minimizer,
                          const Tolerances& tolerances, const CertifyOptions& o) {
  const auto t0 = Clock::now();
  Tolerances tol = tolerances;
  if (!minimizer.corrections && !std::isfinite(tol.residual_rms_pN) &&
      !std::isfinite(tol.residual_max_pN))
    tol.residual_rms_pN = o.first_order_residual_pN;
  Report total;
  total.solver = minimizer.name;
  int escapes = 0, refinements = 0;
  for (;;) {
    Report r = minimizer.run(problem, x, tol);
    add_counts(total, r);
    const Timings sum = total.time;
    const int its = total.iterations, evals = total.evaluations, facts = total.factorizations,
              pcg = total.pcg_iterations, convex = total.convex_steps;
    const double certify_s = total.time.certificate;
    total = r;  // this run's ending, with the counts of all
    total.solver = minimizer.name;
    total.time = sum;
    total.time.certificate = certify_s;
    total.iterations = its, total.evaluations = evals, total.factorizations = facts;
    total.pcg_iterations = pcg, total.convex_steps = convex;
    total.escapes = escapes, total.refinements = refinements;
    auto finish = [&]() {
      total.wall_s = since(t0);
      return total;
    };
    if (!o.verify) {
      total.verification_skipped = true;
      total.minimum_note = "not checked (verify = false)";
      return finish();
    }
    // A run that did not reach its criteria is certified only where rounding stopped it (the
    // L-BFGS line search) and either the criteria are the estimates alone, in case the state is
    // accurate enough all the same, or it met the residual asked for but not the tighter one
    // set after an escape.
    const bool estimates_only = tolerances.needs_correction() &&
                                !std::isfinite(tolerances.residual_rms_pN) &&
                                !std::isfinite(tolerances.residual_max_pN);
    const bool rescue =
        r.stop == StopReason::line_search &&
        (estimates_only || (escapes > 0 && !tolerances.needs_correction() &&
                            tolerances.residual_met(r.residual_rms_pN, r.residual_max_pN)));
    if (!stationary(r.stop) && !rescue) {
      total.minimum_note = "not converged";
      return finish();
    }
    if (rescue && !estimates_only) {
      total.stop = StopReason::residual;
      total.message += "; the residual asked for is met";
    }
    Eigen::VectorXd g;
    problem.value(x, &g);
    ++total.evaluations;
    HessianFactor* factor = minimizer.factor_at ? &minimizer.factor_at(x) : nullptr;
    const Certificate c = certify(problem, x, g, o, factor);
    total.time.certificate += c.wall_s;
    total.factorizations += c.factorizations;
    total.minimum = c.minimum;
    total.minimum_note = c.note;
    total.lowest_eigenvalue = c.lowest_eigenvalue;
    total.curvature_threshold = c.threshold;
    total.rigid_modes = c.rigid_modes;
    if (o.log)
      o.log(std::string(to_string(c.minimum)) + " (" + c.note + "; lowest eigenvalue " +
            format_number(c.lowest_eigenvalue, 3) + " pN/nm, threshold -" +
            format_number(c.threshold, 3) + ", " + format_number(c.wall_s, 3) + " s)");
    if (c.minimum == Minimum::unverified) return finish();
    if (c.minimum == Minimum::saddle) {
      const bool stuck = escapes >= o.max_escapes || c.mode.size() == 0 ||
                         !escape(problem, x, c.mode, c.lowest_eigenvalue, o, total);
      if (stuck) {
        total.stop = StopReason::saddle;
        total.message = "a saddle, not a minimum (" + c.note + "), after " +
                        std::to_string(escapes) + " escapes along negative curvature";
        return finish();
      }
      ++escapes;
      // Stopped near a saddle by a loose residual (or loose estimates), the solver would stop
      // near it again: the run after an escape must get ten times closer to stationary.
      if (std::isfinite(tol.residual_rms_pN)) tol.residual_rms_pN *= 0.1;
      if (std::isfinite(tol.residual_max_pN)) tol.residual_max_pN *= 0.1;
      tol.accuracy_rel *= 0.1;
      tol.decrement_kBT *= 0.1;
      if (o.log) o.log("left the saddle along its lowest mode; minimizing again");
      continue;
    }
    // A verified minimum: the exact correction's estimates.
    const double decrement = -0.5 * g.dot(c.correction);
    total.decrement_kBT = decrement / core::units::kBT;
    total.estimates =
        tolerances.goal ? tolerances.goal->estimate(x, g, c.correction) : std::vector<Estimate>{};
    const double worst = worst_ratio(tolerances, total.estimates, decrement);
    if (worst <= 1) {
      if (!stationary(total.stop)) {
        total.stop = StopReason::accuracy;
        total.message = "converged on the error estimates (" + total.message + ")";
      }
      return finish();
    }
    if (refinements >= o.max_refinements) {
      total.stop = StopReason::max_iterations;
      total.message = "the error estimates stay above the accuracy asked, by " +
                      format_number(worst, 3) + "x, after " + std::to_string(refinements) +
                      " refinements";
      return finish();
    }
    // Tighter: the residual by the factor the estimates are off (errors of a first-order
    // solver's state fall in proportion to its residual), the goal for Newton's own check.
    const double tighter = std::clamp(0.3 / worst, 1e-4, 0.3);
    if (std::isfinite(tol.residual_rms_pN)) tol.residual_rms_pN *= tighter;
    if (std::isfinite(tol.residual_max_pN)) tol.residual_max_pN *= tighter;
    tol.accuracy_rel *= 0.3;
    tol.decrement_kBT *= 0.3;
    ++refinements;
    if (o.log)
      o.log("the error estimates are " + format_number(worst, 3) +
            "x the accuracy asked; minimizing further");
  }
}

}  // namespace erythro::minimizers
