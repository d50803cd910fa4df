#pragma once
// Newton's method with a sparse Cholesky factorization (CHOLMOD), for equilibrium shapes.
//
// H = S + U C U^T is the exact Hessian (S sparse, U C U^T the low-rank part of the global
// terms). The linear algebra is conjugate gradients on H, preconditioned by the exact inverse
// of H + shift I at an earlier iterate (a HessianFactor: CHOLMOD supernodal LL^T of S + shift I,
// the symbolic analysis done once per sparsity pattern and reused across iterations and calls,
// e.g. load steps; the low-rank part by Sherman-Morrison-Woodbury). The factor is refreshed only
// when CG needs more than max_pcg_iterations: on the 28,673-junction network one factorization
// costs as much as ~35 preconditioned CG iterations (the hinges couple second neighbours, which
// makes the factor dense). Right after a refresh CG converges in one iteration.
//
// Two globalizations (docs/model.md, "Newton's method"; docs/performance.md compares them):
// - trust_region (default): Steihaug-Toint truncated CG on the exact H in the norm of the
//   preconditioner, ||s||_M <= Delta. Negative curvature met by CG is followed to the region's
//   boundary, so saddle regions are crossed by the curvature they have instead of by shifting
//   it away; the factor is kept across iterations (any positive-definite M will do: where S is
//   not positive definite at a refresh, the convex approximation's factor is used). Delta grows
//   x2 after a good step on the boundary and shrinks to ||s||_M / 4 after a poor one.
// - levenberg_marquardt: CG on H + lm I with a line search; where H + lm I is not positive
//   definite lm grows x100 (a refactorization each), past max_exact_shift the step is the
//   Newton step of the convex approximation (core::HessianKind::convex).
// Both take only feasible steps (Problem::max_step), accept at rounding level a step that
// lowers the force residual, and try an accepted full Newton step at twice its length (the 1/A
// and 1/(1 - x) walls of Eqs. 7 and 9 make Newton steps short near slivers).
//
// Stopping: on the tolerances (minimizers/solver.hpp). The decrement and the goal's error
// estimates are checked with the Newton correction of the iterate (the CG solution, when it is
// an interior, exact-Hessian step); the certified ending (minimizers/certify.hpp) then checks
// them again with an exact factorization at the final state.
#include <Eigen/Core>
#include <memory>

#include "minimizers/hessian_factor.hpp"
#include "minimizers/problem.hpp"
#include "minimizers/solver.hpp"

namespace erythro::minimizers {

enum class HessianChoice { automatic, exact, convex };
enum class Globalization { trust_region, levenberg_marquardt };

struct NewtonOptions {
  Tolerances tolerances;
  Globalization globalization = Globalization::trust_region;
  HessianChoice hessian = HessianChoice::automatic;
  // Floor of the shift, relative to the mean diagonal entry of S: makes the rigid-body null
  // modes factorizable (the gradient has no component along them).
  double shift_floor = 1e-9;
  // Levenberg-Marquardt: largest shift of the exact Hessian (relative) before the convex
  // approximation is used.
  double max_exact_shift = 1e-3;
  // PCG iterations per Newton step before the preconditioning factorization is refreshed.
  int max_pcg_iterations = 20;
  // Trust region (docs/performance.md, "Newton on non-convex paths", measured these): a step
  // goes at most this fraction of the way to the domain's boundary ...
  double boundary_fraction = 0.5;
  // ... is halved up to this many times before the region shrinks ...
  int backtracks = 4;
  // ... and a good step on the boundary grows the region by this factor.
  double radius_growth = 4;
  // Shifts of the exact Hessian tried for the preconditioner (1e-6, 1e-4, 1e-2 of its mean
  // diagonal) before the convex approximation, where S + floor I is not positive definite.
  int preconditioner_shifts = 3;
  double armijo = 1e-4;
  int max_backtracks = 40;
  ProgressCallback progress;
};

class Newton {
 public:
  explicit Newton(NewtonOptions options = {});
  ~Newton();
  Newton(const Newton&) = delete;
  Newton& operator=(const Newton&) = delete;
  // Minimizes from x (3N, feasible) in place. Reuses the symbolic factorization of the previous
  // call when the Hessian's sparsity pattern is the same.
  Report minimize(const Problem& problem, Eigen::VectorXd& x);
  NewtonOptions& options() { return options_; }

  // The preconditioner a call leaves to the next: the iterate whose Hessian (of `kind`, plus
  // `shift` times I) was factorized last; `at` is empty if there is none. Saved with a
  // checkpoint and restored, it makes the next minimize() take the same iterates, bit for bit,
  // as the solver it was taken from: a resumed load ramp is then the uninterrupted one.
  struct Preconditioner {
    Eigen::VectorXd at;
    double shift = 0;  // absolute
    core::HessianKind kind = core::HessianKind::exact;
    bool positive_part = true;  // only the positive part of the low-rank term
  };
  Preconditioner preconditioner() const;
  // Factorizes `problem`'s Hessian at p.at again. The Hessian must be that of the problem p was
  // taken with, up to terms linear in x (e.g. the dead loads of another load step). Throws
  // erythro::Error if the factorization fails or p.at has the wrong size.
  void restore(const Problem& problem, const Preconditioner& p);

  // The factor Newton preconditions with, handed to the certified ending to factorize the
  // exact Hessian at x (minimizers/certify.hpp): the next minimize() then starts from that
  // factor, exact at its start (a load step changes only terms linear in x), and the symbolic
  // analysis is shared.
  HessianFactor& factor_at(const Eigen::VectorXd& x);
  // That factor if it is the certified ending's at exactly x (the exact Hessian, shifted, with
  // the rigid modes bordered out), else null: for further solves at x, such as the
  // implicit-function theorem's (minimizers/sensitivity.hpp).
  const HessianFactor* certified_factor(const Eigen::VectorXd& x) const;

 private:
  struct Factor;
  struct Run;
  NewtonOptions options_;
  std::unique_ptr<Factor> factor_;
};

}  // namespace erythro::minimizers
