#pragma once
// Newton's method with a sparse Cholesky factorization (CHOLMOD), for equilibrium shapes.
//
// Each iteration solves (S + shift I + U C U^T) d = -g, S the sparse part of the Hessian and
// U C U^T the low-rank part of the global terms, by conjugate gradients preconditioned with the
// exact inverse of that matrix at an earlier iterate: S factorized by CHOLMOD (supernodal; the
// symbolic analysis is done once per sparsity pattern and reused across iterations and calls,
// e.g. load steps), the low-rank part applied by the Sherman-Morrison-Woodbury formula. A
// factorization costs as much as ~40 preconditioned CG iterations on a 28,673-junction network
// (the hinges couple second neighbours, which makes the factor dense), so it is refreshed only
// when CG needs more than max_pcg_iterations; right after a refresh CG converges in one. The small shift keeps S
// positive definite along the rigid-body modes of a free cell (three translations, and three
// rotations without loads), along which the gradient has no component. Where the exact Hessian
// is not positive definite the shift grows (Levenberg-Marquardt) until it is, and shrinks again
// by 10 per iteration; past max_exact_shift the iteration uses the convex approximation
// (core::HessianKind::convex) for a few iterations instead. A
// backtracking line search takes only feasible steps (Problem::max_step) and needs the
// Armijo decrease; near convergence, where energy differences reach rounding level, it accepts a
// step that lowers the force residual.
#include <Eigen/Core>
#include <memory>

#include "minimizers/problem.hpp"
#include "minimizers/solver.hpp"

namespace erythro::minimizers {

enum class HessianChoice { automatic, exact, convex };

struct NewtonOptions {
  Tolerances tolerances;
  HessianChoice hessian = HessianChoice::automatic;
  // Shift of S relative to its mean diagonal entry: the floor, which only needs to make the
  // rigid-body modes factorizable, and the growth when even the convex Hessian fails.
  double shift_floor = 1e-9;
  // Largest shift of the exact Hessian (relative) before the convex approximation is used.
  double max_exact_shift = 1e-1;
  int convex_iterations = 3;  // after the exact Hessian fails, before trying it again
  // PCG iterations per Newton step before the preconditioning factorization is refreshed.
  int max_pcg_iterations = 20;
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

 private:
  struct Factor;
  NewtonOptions options_;
  std::unique_ptr<Factor> factor_;
};

}  // namespace erythro::minimizers
