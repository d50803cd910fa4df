#pragma once
// What a solver sees of an energy: value, gradient, Hessian and the largest feasible step.
// The Newton and L-BFGS minimizers (and the CGMD integrator) use only this interface.
#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <string>

#include "core/energy.hpp"
#include "core/hessian.hpp"

namespace erythro::minimizers {

// The force residual of a gradient laid out as (x0, y0, z0, x1, ...): the RMS and the largest
// vertex force |dF/dx_v| in pN.
struct Residual {
  double rms = 0, max = 0;
};
Residual residual(const Eigen::VectorXd& gradient);

class Problem {
 public:
  virtual ~Problem() = default;
  virtual int dimension() const = 0;
  // The objective at x, and its gradient if asked; +inf outside the domain (gradient unset).
  virtual double value(const Eigen::VectorXd& x, Eigen::VectorXd* gradient) const = 0;
  // The Hessian at x; false outside the domain.
  virtual bool hessian(const Eigen::VectorXd& x, core::Hessian& H,
                       core::HessianKind kind) const = 0;
  // The largest t such that x + s d stays in the domain for every s in [0, t); +inf if the
  // whole ray does.
  virtual double max_step(const Eigen::VectorXd& x, const Eigen::VectorXd& d) const {
    (void)x, (void)d;
    return std::numeric_limits<double>::infinity();
  }
  // Why x is outside the domain, in words (for error messages); empty if it is inside.
  virtual std::string describe_infeasibility(const Eigen::VectorXd& x) const {
    return std::isfinite(value(x, nullptr)) ? std::string() : "outside the energy's domain";
  }
};

// Eq. 1 over the junction positions. Its domain: every link shorter than its Lmax and every
// plaquette with positive area and its normal not reversed with respect to where the step
// starts (N(s) . N(0) > 0), so that no step folds the surface over.
class EnergyProblem : public Problem {
 public:
  explicit EnergyProblem(const core::Energy& energy) : energy_(energy) {}
  int dimension() const override { return 3 * energy_.topology().num_vertices(); }
  double value(const Eigen::VectorXd& x, Eigen::VectorXd* gradient) const override;
  bool hessian(const Eigen::VectorXd& x, core::Hessian& H, core::HessianKind kind) const override;
  double max_step(const Eigen::VectorXd& x, const Eigen::VectorXd& d) const override;
  std::string describe_infeasibility(const Eigen::VectorXd& x) const override;
  const core::Energy& energy() const { return energy_; }

 private:
  const core::Energy& energy_;
};

inline Eigen::Map<const Eigen::VectorXd> flat(const mesh::Points& x) {
  return {x.data(), x.size()};
}
inline mesh::Points points(const Eigen::VectorXd& x) {
  return Eigen::Map<const mesh::Points>(x.data(), 3, x.size() / 3);
}

}  // namespace erythro::minimizers
