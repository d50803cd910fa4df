#pragma once
// The numbers the studies report about a cell, as the goal of the certified ending
// (minimizers/certify.hpp): each observable's value at a state x and its a-posteriori error
// estimate, the change q(x + dx) - q(x) that the Newton correction dx = -H^-1 g would make
// (grad(q) . dx to first order; the diameter along the farthest pair of x and the thickness
// along the axis of x, so that a change of pair or of a degenerate axis does not count as
// error). The energy's estimate is the decrement g^T H^-1 g / 2.
#include <utility>
#include <vector>

#include "core/energy.hpp"
#include "minimizers/solver.hpp"

namespace erythro::studies {

class CellGoal : public minimizers::Goal {
 public:
  // shape: energy, area, volume, diameter, thickness, centre thickness (erythro relax).
  // tweezers: energy, area, volume, axial and transverse diameter about the loaded vertices of
  // `unit_loads` (the ramp's, studies/tweezers.hpp).
  enum class Set { shape, tweezers };
  CellGoal(const core::Energy& energy, Set set, std::vector<core::PointLoad> unit_loads = {});
  std::vector<minimizers::Estimate> estimate(const Eigen::VectorXd& x, const Eigen::VectorXd& g,
                                             const Eigen::VectorXd& dx) const override;

 private:
  const core::Energy& energy_;
  Set set_;
  std::vector<core::PointLoad> unit_loads_;
};

// The derivatives of a goal's observables (all but the energy) along a displacement field dx
// (3N): (q(x + e dx) - q(x - e dx)) / 2e, with e moving no junction by more than 1e-4 nm. The
// observables are piecewise smooth in x (a diameter's farthest pair, the thickness's axis held
// at x's), so the central difference is exact to about 1e-8 of the derivative. By name, e.g.
// "diameter_um".
std::vector<std::pair<std::string, double>> directional_derivatives(const minimizers::Goal& goal,
                                                                    const Eigen::VectorXd& x,
                                                                    const Eigen::VectorXd& dx);

// The estimates as JSON keys: {"<name>_err": error} for each (e.g. "axial_um_err").
template <class Json>
void add_estimates(Json& j, const std::vector<minimizers::Estimate>& estimates) {
  for (const auto& e : estimates) j[e.name + "_err"] = e.error;
}

}  // namespace erythro::studies
