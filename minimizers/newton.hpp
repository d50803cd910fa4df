#pragma once
// Newton's method with a sparse Cholesky factorization (CHOLMOD), for equilibrium shapes.
//
// Each step solves (H + lm I) d = -g, H = S + U C U^T the Hessian (S sparse, U C U^T the
// low-rank part of the global terms), by conjugate gradients preconditioned with the exact
// inverse of that matrix at an earlier iterate: S + lm I factorized by CHOLMOD (supernodal; the
// symbolic analysis is done once per sparsity pattern and reused across iterations and calls,
// e.g. load steps), the low-rank part applied by the Sherman-Morrison-Woodbury formula. The
// factor is refreshed only when CG needs more than max_pcg_iterations: on the 28,673-junction
// network one factorization costs as much as ~35 preconditioned CG iterations (the hinges
// couple second neighbours, which makes the factor dense). Right after a refresh CG converges
// in one iteration.
//
// The shift lm (relative to the mean diagonal entry of S) has a floor that only makes the
// rigid-body modes of a free cell factorizable (three translations, and three rotations
// without loads); the gradient has no component along them. Where the exact Hessian is not
// positive definite (saddle regions, compressed links), lm grows x100 (Levenberg-Marquardt)
// and shrinks x10 per step afterwards. Past max_exact_shift the step is the Newton step of the
// convex approximation (core::HessianKind::convex). A backtracking line search takes only
// feasible steps (Problem::max_step) and needs the Armijo decrease. A full step is also tried
// at twice the length; the 1/A and 1/(1 - x) walls of Eqs. 7 and 9 make Newton steps short
// near slivers. Near convergence, where energy differences reach rounding level, it accepts a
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
  // Floor of the shift lm, relative to the mean diagonal entry of S.
  double shift_floor = 1e-9;
  // Largest shift of the exact Hessian (relative) before the convex approximation is used.
  double max_exact_shift = 1e-3;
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

  // The preconditioner a call leaves to the next: the iterate whose Hessian (of `kind`, plus
  // `shift` times I) was factorized last; `at` is empty if there is none. Saved with a
  // checkpoint and restored, it makes the next minimize() take the same iterates, bit for bit,
  // as the solver it was taken from: a resumed load ramp is then the uninterrupted one.
  struct Preconditioner {
    Eigen::VectorXd at;
    double shift = 0;  // absolute
    core::HessianKind kind = core::HessianKind::exact;
  };
  Preconditioner preconditioner() const;
  // Factorizes `problem`'s Hessian at p.at again. The Hessian must be that of the problem p was
  // taken with, up to terms linear in x (e.g. the dead loads of another load step). Throws
  // erythro::Error if the factorization fails or p.at has the wrong size.
  void restore(const Problem& problem, const Preconditioner& p);

 private:
  struct Factor;
  NewtonOptions options_;
  std::unique_ptr<Factor> factor_;
};

}  // namespace erythro::minimizers
