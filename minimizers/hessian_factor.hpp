#pragma once
// One sparse factorization of the Hessian of Eq. 1, shifted, for everything that solves with it:
// Newton's preconditioner, the certificate of a minimum (minimizers/certify.hpp) and the
// shift-invert Lanczos of minimizers/stability.hpp.
//
// H = S + U C U^T (core/hessian.hpp). The factorization is CHOLMOD's supernodal LL^T of
// K = S + shift I; the symbolic analysis is done once per sparsity pattern and reused. The
// low-rank part enters by Sherman-Morrison-Woodbury with C diagonalized, U C U^T =
// Ut diag(s) Ut^T, s = +-1 (|eigenvalues|^(1/2) folded into Ut, so the small matrix below is
// well scaled whatever C's magnitude):
//   B = H + shift I = K + Ut diag(s) Ut^T,  B^-1 = K^-1 - W M^-1 W^T,  W = K^-1 Ut,
//   M = diag(s) + Ut^T W.
// Optionally the rigid-body modes Q (orthonormal columns) are bordered out: on range(P),
// P = I - Q Q^T, (P H P + shift I)^-1 P b = P (B^-1 b - Y G^-1 Q^T B^-1 b), Y = B^-1 Q,
// G = Q^T Y.
//
// Inertia (Haynsworth; Sylvester's law through the Schur complements of [[K, Ut], [Ut^T,
// -diag(s)]] and [[B, Q], [Q^T, 0]]): with K positive definite,
//   neg(B) = pos(M) - pos(diag(s)),   neg(P H P + shift I on range(P)) = neg(B) + pos(G) - r.
// A successful factorization of K alone proves nothing about B when C is indefinite (Eq. 15) or
// S is not H; these counts do. They hold for this H and this shift only: a factor of another
// iterate or another shift is no certificate.
#include <Eigen/Core>
#include <memory>

#include "core/hessian.hpp"

namespace erythro::minimizers {

// An upper bound on the lowest eigenvalue of S, the Hessian's sparse part: the lowest Rayleigh
// quotient of S on span(U, Q), the low-rank factors and the rigid modes (+inf if both are
// empty). S + shift I cannot be factorized below -bound. Where S is indefinite at a minimum
// it is along these: a rotation the loads leave free has S q ~ -A g, of either sign at a
// residual g, and the constraints' dense stiffness U C U^T is what H has and S lacks.
double sparse_curvature_bound(const core::Hessian& H, const Eigen::MatrixXd& Q);

class HessianFactor {
 public:
  HessianFactor();
  ~HessianFactor();
  HessianFactor(const HessianFactor&) = delete;
  HessianFactor& operator=(const HessianFactor&) = delete;

  // Factorizes H + shift I (shift absolute, pN/nm; may be negative) and prepares the Woodbury
  // and rigid-mode parts (Q: 3N x r orthonormal, r may be 0). With `positive_part_only`, only
  // the positive part of U C U^T is kept (a positive-definite preconditioner even where C is
  // indefinite). False if K = S + shift I is not positive definite, or M or G is singular to
  // rounding (then nothing may be solved with it).
  bool factorize(const core::Hessian& H, double shift, const Eigen::MatrixXd& Q = {},
                 bool positive_part_only = false);
  bool valid() const { return valid_; }
  bool positive_part_only() const { return positive_part_only_; }
  void invalidate() { valid_ = false; }
  double shift() const { return shift_; }
  Eigen::Index rows() const;

  // (H + shift I)^-1 r, the low-rank part by Woodbury; no rigid projection.
  Eigen::MatrixXd solve(const Eigen::MatrixXd& r) const;
  // (P H P + shift I)^-1 P b on range(P), with the rigid modes given to factorize().
  Eigen::VectorXd solve_projected(const Eigen::VectorXd& b) const;
  // Negative eigenvalues of P H P + shift I on range(P) (of H + shift I if no Q was given).
  int negative_eigenvalues() const { return negative_; }
  int rigid_modes() const { return static_cast<int>(Q_.cols()); }
  // CHOLMOD's numeric factorizations and symbolic analyses so far.
  int factorizations() const { return factorizations_; }
  int analyses() const { return analyses_; }

 private:
  struct Cholmod;
  std::unique_ptr<Cholmod> llt_;
  bool valid_ = false, positive_part_only_ = false;
  double shift_ = 0;
  int negative_ = 0, factorizations_ = 0, analyses_ = 0;
  Eigen::MatrixXd Ut_, W_, Minv_, Q_, Y_, Ginv_;
  Eigen::VectorXd s_;
};

}  // namespace erythro::minimizers
