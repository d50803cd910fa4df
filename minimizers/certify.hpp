#pragma once
// The certified ending every minimizer shares (Newton, L-BFGS, FIRE, damped CGMD): a run that
// stops at a stationary point is checked for second-order optimality, left along its negative
// curvature if it is a saddle, and given a-posteriori error estimates from the exact Newton
// correction; docs/model.md, "Certified equilibria".
//
// Second-order test. With H the exact Hessian at x (its low-rank global parts included), Q the
// free rigid-body modes (minimizers/stability.hpp: translations, and the rotations the loads
// leave free) and P = I - Q Q^T, x is a verified local minimum when no eigenvalue of P H P on
// range(P) is below -tau. The test is one inertia count: a HessianFactor of H + tau I with Q
// bordered out (CHOLMOD LL^T of S + tau I, Haynsworth through the Woodbury and bordered Schur
// complements) has zero negative eigenvalues exactly when every eigenvalue is above -tau. The
// lowest eigenvalue is then reported from a few shift-invert Lanczos steps with the same factor.
// Where S + tau I is not positive definite (a deflated cell's pressure terms can make the
// sparse part indefinite while H is not), the shift is raised x10 until it is; the inertia then
// bounds the spectrum from below by -shift and Lanczos decides (the note says so).
//
// The threshold tau = 2 thermal_kBT kBT / (N l^2), N junctions, l the RMS distance of the
// junctions from their centroid (the cell's size): a unit eigenvector spread over the cell,
// scaled to an RMS junction displacement of l (the whole cell's size), lowers the energy by
// tau (l sqrt N)^2 / 2 = thermal_kBT kBT along a mode of curvature -tau. A negative mode
// shallower than that cannot gain one kBT over any displacement that keeps the shape a cell:
// thermally it is flat, and its sign means nothing. (Paper tweezers cell, 28,673 junctions:
// tau = 2.6e-11 pN/nm; the softest physical mode in the studies, the disc-to-cup mode of the
// deflated cell near its threshold, is 1e-9..1e-6 pN/nm at that size.)
//
// Error estimates. At a verified minimum dx = -(P H P + tau I)^-1 P g, the exact Newton
// correction with the same factor; the goal's observables get error(q) = q(x + dx) - q(x),
// grad(q) . dx to first order, and the energy (g^T H^-1 g)/2, the decrement. They estimate the
// distance to the nearby minimum, not the discretization error.
#include <Eigen/Core>
#include <functional>

#include "minimizers/problem.hpp"
#include "minimizers/solver.hpp"
#include "minimizers/stability.hpp"

namespace erythro::minimizers {

struct CertifyOptions {
  bool verify = true;  // false: skip the check (faster), and say "unverified"
  RigidModes rigid = RigidModes::automatic;
  double thermal_kBT = 1;   // sets the threshold tau (above)
  int max_escapes = 5;      // saddles left along negative curvature before giving up
  int max_refinements = 4;  // re-runs with tighter tolerances while the estimates are too large
  // A first-order solver (L-BFGS, FIRE, CGMD) stops on the residual only; when the tolerances
  // leave it off, it starts from this (pN RMS) and is tightened by the estimates.
  double first_order_residual_pN = 1e-3;
  // The escape's first try: an RMS junction displacement of this fraction of l along the mode.
  double escape_fraction = 0.02;
  // Lanczos for the reported lowest eigenvalue: basis size and Spectra's relative tolerance.
  int lanczos_ncv = 12;
  double lanczos_tolerance = 1e-6;
  // Told what the ending does (the verdict, an escape, a refinement), for progress lines.
  std::function<void(const std::string&)> log;
};

struct Certificate {
  Minimum minimum = Minimum::unverified;
  std::string note;  // how it was decided, or why it could not be
  double lowest_eigenvalue = std::numeric_limits<double>::quiet_NaN();    // pN/nm
  double eigenvalue_residual = std::numeric_limits<double>::quiet_NaN();  // ||H v - lambda v||
  double threshold = 0;                                                   // tau, pN/nm
  double shift = 0;  // of the factor the inertia was counted with (tau, or above)
  int rigid_modes = 0;
  int factorizations = 0;
  Eigen::VectorXd mode;        // the lowest non-rigid eigenvector (unit), if known
  Eigen::VectorXd correction;  // dx, at a verified minimum
  double wall_s = 0;
};

// The threshold tau (pN/nm) at x for `thermal_kBT` (above).
double curvature_threshold(const Eigen::VectorXd& x, double thermal_kBT);

// Conjugate gradients for (P H P + shift I) y = P b on range(P) (P = I - Q Q^T), preconditioned
// by `factor` (a factorization with Q at the same or a larger shift), to a relative residual of
// 1e-10 or 500 iterations: the correction where S + tau I could not be factorized, and the
// implicit-function solve of minimizers/sensitivity.hpp (shift 0).
Eigen::VectorXd projected_cg(const core::Hessian& H, const Eigen::MatrixXd& Q, double shift,
                             const HessianFactor& factor, const Eigen::VectorXd& b);

// The second-order test at x (gradient g) and, at a verified minimum, the Newton correction.
// With `factor`, the factorization is done in it (its symbolic analysis reused, and left to the
// caller, e.g. as Newton's next preconditioner).
Certificate certify(const Problem& problem, const Eigen::VectorXd& x, const Eigen::VectorXd& g,
                    const CertifyOptions& options = {}, HessianFactor* factor = nullptr);

// A minimizer as the ending runs it: from x in place, to the given tolerances. `corrections`:
// it checks the decrement and the goal itself (Newton); otherwise it stops on the residual only.
struct Minimizer {
  std::string name;
  std::function<Report(const Problem&, Eigen::VectorXd&, const Tolerances&)> run;
  bool corrections = false;
  // If set, the factor to certify x in (Newton::factor_at); else the ending has its own.
  std::function<HessianFactor&(const Eigen::VectorXd& x)> factor_at;
};

// Runs `minimizer` from x to `tolerances`, then the certified ending: certify; at a saddle,
// leave it along its lowest mode (both signs tried, the lower kept) and run again (at most
// max_escapes times); at a verified minimum, estimate the goal's errors with the exact
// correction and, while they or the decrement are above the tolerances, run again with tighter
// ones (at most max_refinements times). The report adds up every run's counts and carries the
// certificate's verdict, the lowest eigenvalue, the estimates and the decrement; it is
// converged() only at a verified minimum (or unverified on request, verify = false).
Report minimize_certified(const Problem& problem, Eigen::VectorXd& x, const Minimizer& minimizer,
                          const Tolerances& tolerances, const CertifyOptions& options = {});

}  // namespace erythro::minimizers
