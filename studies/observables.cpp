#include "studies/observables.hpp"

#include <cmath>

#include "mesh/surface.hpp"
#include "studies/relax.hpp"
#include "studies/tweezers.hpp"

namespace erythro::studies {

CellGoal::CellGoal(const core::Energy& energy, Set set, std::vector<core::PointLoad> unit_loads)
    : energy_(energy), set_(set), unit_loads_(std::move(unit_loads)) {}

std::vector<minimizers::Estimate> CellGoal::estimate(const Eigen::VectorXd& xv,
                                                     const Eigen::VectorXd& g,
                                                     const Eigen::VectorXd& dx) const {
  const mesh::Topology& top = energy_.topology();
  const mesh::Points x = minimizers::points(xv), y = minimizers::points(xv + dx);
  std::vector<minimizers::Estimate> out;
  // The energy: the quadratic model's gain, judged against the size of its terms (the total
  // with the loads' work passes through zero along a ramp).
  const core::EnergyTerms e = energy_.evaluate(x);
  double size = 0;
  for (double v : e.value) size += std::abs(v);
  out.push_back({"energy_pN_nm", e.total(), 0.5 * g.dot(dx), size});
  const double area = mesh::total_area(top, x), volume = mesh::enclosed_volume(top, x);
  out.push_back({"area_nm2", area, mesh::total_area(top, y) - area});
  out.push_back({"volume_nm3", volume, mesh::enclosed_volume(top, y) - volume});
  if (set_ == Set::tweezers) {
    const Diameters a = tweezers_diameters(x, unit_loads_), b = tweezers_diameters(y, unit_loads_);
    out.push_back({"axial_um", a.axial_um, b.axial_um - a.axial_um});
    out.push_back({"transverse_um", a.transverse_um, b.transverse_um - a.transverse_um});
    return out;
  }
  const ShapeMetrics a = shape_metrics(top, x);
  const auto [i, j] = farthest_pair(x);
  const double d = (y.col(i) - y.col(j)).norm() * 1e-3;
  const ShapeMetrics b = shape_metrics(top, y, false, &a.axis);
  // Lengths that may close up (a dimple's centre thickness) are judged against the cell's size.
  const double cell = 0.01 * a.diameter_um;
  out.push_back({"diameter_um", a.diameter_um, d - a.diameter_um});
  out.push_back({"thickness_um", a.thickness_um, b.thickness_um - a.thickness_um, cell});
  out.push_back({"center_thickness_um", a.center_thickness_um,
                 b.center_thickness_um - a.center_thickness_um, cell});
  return out;
}

std::vector<std::pair<std::string, double>> directional_derivatives(const minimizers::Goal& goal,
                                                                    const Eigen::VectorXd& x,
                                                                    const Eigen::VectorXd& dx) {
  std::vector<std::pair<std::string, double>> out;
  const double largest = minimizers::points(dx).colwise().norm().maxCoeff();
  const double e = largest > 0 ? 1e-4 / largest : 1.0;
  const Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
  const auto plus = goal.estimate(x, g, e * dx), minus = goal.estimate(x, g, -e * dx);
  for (size_t k = 0; k < plus.size(); ++k)
    if (plus[k].name != "energy_pN_nm")
      out.push_back({plus[k].name, (plus[k].error - minus[k].error) / (2 * e)});
  return out;
}

}  // namespace erythro::studies
