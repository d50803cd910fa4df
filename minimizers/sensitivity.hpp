#pragma once
// The implicit-function theorem (IFT) at an equilibrium: where g(x, theta) = dF/dx = 0 holds
// for every theta near theta*, the equilibrium moves as
//   H dx/dtheta = -dg/dtheta,
// H the exact Hessian of Eq. 1 at x (core/parameter_derivatives.hpp gives dg/dtheta). H is
// singular along the free rigid-body modes Q (minimizers/stability.hpp: the translations, and
// the rotation about the loads' axis under the tweezers): there dx/dtheta is undetermined,
// and dg/dtheta has no component along them (the energy's terms are invariant under them and
// the loads exert no net force or torque about their axis). The solve is on range(P),
// P = I - Q Q^T: dx = -(P H P)^-1 P dg/dtheta, the sensitivity with no rigid motion in it. An
// observable that a rigid mode leaves unchanged (the tweezers' diameters, the cell's area)
// then has a well-defined derivative grad(q) . dx. docs/model.md, "Sensitivities".
//
// One factorization per state serves every parameter: P H P + tau I (the certificate's shift,
// raised x100 where S + tau I is not positive definite) preconditions conjugate gradients on
// P H P itself, which converge in a few iterations at a minimum. The symbolic analysis is kept
// across states (e.g. the load steps of a ramp).
#include <Eigen/Core>

#include "core/hessian.hpp"
#include "minimizers/hessian_factor.hpp"
#include "minimizers/problem.hpp"

namespace erythro::minimizers {

class EquilibriumSensitivity {
 public:
  // Prepares the solves at x, a local minimum of `problem`. Throws erythro::Error if the
  // Hessian is undefined there, no shift makes it factorizable, or P H P has a negative
  // eigenvalue below the shift (x is not a minimum: the sensitivities of a saddle are not
  // those of an equilibrium anyone observes).
  // `certified`: a factor of the shifted Hessian at x with the same rigid modes bordered out
  // (the certified ending's, Newton::certified_factor), used instead of a new factorization.
  void prepare(const Problem& problem, const Eigen::VectorXd& x,
               const HessianFactor* certified = nullptr);
  struct Solution {
    Eigen::VectorXd dx;     // dx/dtheta on range(P)
    double residual = 0;    // ||P (H dx + dg)|| / ||P dg||, the solve's own error
    double rigid_part = 0;  // ||Q^T dg|| / ||dg||: how far dg is from the IFT's assumption
  };
  // dx/dtheta = -(P H P)^-1 P dg for dg = dg/dtheta (3N).
  Solution solve(const Eigen::VectorXd& dg) const;
  double shift() const { return use_->shift(); }
  int rigid_modes() const { return static_cast<int>(Q_.cols()); }

 private:
  core::Hessian H_;
  Eigen::MatrixXd Q_;
  HessianFactor factor_;
  const HessianFactor* use_ = &factor_;  // factor_, or the certified ending's
};

}  // namespace erythro::minimizers
