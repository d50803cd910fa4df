#include "minimizers/sensitivity.hpp"

#include <algorithm>

#include "base/error.hpp"
#include "base/format.hpp"
#include "minimizers/certify.hpp"
#include "minimizers/stability.hpp"

namespace erythro::minimizers {

void EquilibriumSensitivity::prepare(const Problem& problem, const Eigen::VectorXd& x,
                                     const HessianFactor* certified) {
  factor_.invalidate();
  use_ = &factor_;
  if (!problem.hessian(x, H_, core::HessianKind::exact))
    throw Error("sensitivity: the Hessian is undefined at this state");
  Q_ = free_rigid_modes(problem, x, RigidModes::automatic);
  if (certified && certified->valid() && certified->rigid_modes() == Q_.cols() &&
      certified->negative_eigenvalues() == 0) {
    use_ = certified;
    return;
  }
  const double tau = curvature_threshold(x, 1.0);
  const double cap = 1e3 * std::max(H_.sparse.diagonal().cwiseAbs().mean(), tau);
  for (double shift = tau; shift <= cap; shift *= 100)
    if (factor_.factorize(H_, shift, Q_)) break;
  if (!factor_.valid())
    throw Error("sensitivity: no shift up to " + format_number(cap, 3) +
                " pN/nm makes the Hessian factorizable");
  if (factor_.negative_eigenvalues() > 0)
    throw Error("sensitivity: the state is not a local minimum (" +
                std::to_string(factor_.negative_eigenvalues()) +
                " eigenvalues of the Hessian below -" + format_number(factor_.shift(), 3) +
                " pN/nm)");
}

EquilibriumSensitivity::Solution EquilibriumSensitivity::solve(const Eigen::VectorXd& dg) const {
  if (!use_->valid()) throw Error("sensitivity: solve() before prepare()");
  Solution s;
  const double norm = dg.norm();
  if (!(norm > 0)) {
    s.dx = Eigen::VectorXd::Zero(dg.size());
    return s;
  }
  Eigen::VectorXd b = dg;
  if (Q_.cols() > 0) {
    const Eigen::VectorXd rigid = Q_.transpose() * dg;
    s.rigid_part = rigid.norm() / norm;
    b -= Q_ * rigid;
  }
  s.dx = -projected_cg(H_, Q_, 0.0, *use_, b);
  Eigen::VectorXd r = H_.apply(s.dx) + b;
  if (Q_.cols() > 0) r -= Q_ * (Q_.transpose() * r);
  s.residual = b.norm() > 0 ? r.norm() / b.norm() : 0.0;
  return s;
}

}  // namespace erythro::minimizers
