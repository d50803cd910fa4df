#include "studies/sphere_bending.hpp"

#include <Eigen/Geometry>

#include "core/energy.hpp"
#include "core/units.hpp"
#include "mesh/generators.hpp"

namespace erythro::studies {

double predicted_sphere_bending(const mesh::Surface& s, double radius, double k) {
  double sum = 0;
  for (const auto& h : s.topology.hinges()) {
    auto cot = [&](int apex) {
      const Eigen::Vector3d u = s.x.col(h.a) - s.x.col(apex), v = s.x.col(h.b) - s.x.col(apex);
      return u.dot(v) / u.cross(v).norm();
    };
    const double e = (s.x.col(h.a) - s.x.col(h.b)).norm();
    const double lstar = 0.5 * e * (cot(h.c) + cot(h.d));
    sum += lstar * lstar;
  }
  return k * sum / (2 * radius * radius);
}

std::vector<SphereBendingRow> sphere_bending_table(const core::Parameters& params, int min_level,
                                                   int max_level, double radius) {
  core::Parameters p = params;
  p.theta0_deg = 0;
  p.bending = core::BendingModel::eq4;
  p.scale_wlc = p.scale_plaquette = p.scale_surface = p.scale_volume = 0;
  p.scale_bending = 1;
  const double k = p.k_bend_kBT * core::units::kBT;
  const double eight_pi_kappa = 4 * core::units::pi * k / std::sqrt(3.0);  // 8 pi k/(2 sqrt 3)
  std::vector<SphereBendingRow> rows;
  for (int level = min_level; level <= max_level; ++level) {
    const mesh::Surface s = mesh::icosphere(level, radius);
    const core::Energy e(s.topology, p, s.x);
    const double energy = e.evaluate(s.x)[core::Term::bending];
    const double predicted = predicted_sphere_bending(s, radius, k);
    rows.push_back(
        {level, s.topology.num_vertices(), energy, predicted, predicted / eight_pi_kappa});
  }
  return rows;
}

}  // namespace erythro::studies
