// Bending energy of spheres, Eq. 4 with theta0 = 0: equal to 8 pi kappa = 4 pi k_bend / sqrt(3)
// for equilateral triangles; icospheres converge to that value times the shape factor of their
// tessellation, and to the small-angle prediction for the mesh at hand at second order.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

#include "core/units.hpp"
#include "mesh/generators.hpp"
#include "mesh/surface.hpp"
#include "studies/sphere_bending.hpp"

using namespace erythro;

TEST(SphereBending, ConvergesToTheTessellationPredictionAtSecondOrder) {
  const auto rows = studies::sphere_bending_table(core::Parameters{}, 2, 6, 3270.0);
  double prev = 1;
  for (const auto& r : rows) {
    const double err = std::abs(r.energy_pN_nm / r.predicted_pN_nm - 1);
    // The error falls ~4x per level (the link length halves).
    EXPECT_LT(err, prev / 3.5) << "level " << r.level;
    prev = err;
  }
  EXPECT_LT(prev, 1e-4);  // level 6
}

namespace {

// The shape factor S = sqrt(3) sum_h l*_h^2 / (8 pi R^2) from the mesh's geometry alone, with
// l*_h the distance between the circumcentres of the hinge's two triangles unfolded into one
// plane (computed here from explicit circumcentres, not the cotangent formula the study uses).
// For equilateral triangles of side e, l* = e / sqrt(3) and S is the area of the flat
// triangles over the sphere's, 1 in the limit.
double shape_factor(const mesh::Surface& s, double R) {
  double sum = 0;
  for (const auto& h : s.topology.hinges()) {
    const Eigen::Vector3d a = s.x.col(h.a), e = s.x.col(h.b) - a;
    const double l = e.norm();
    const Eigen::Vector3d u = e / l;
    // In the plane of each triangle: u along the link from a, v towards the apex. The
    // circumcentre of (0,0), (l,0), (p,q) is at (l/2, (p^2 + q^2 - p l) / (2q)); unfolded, the
    // two apexes lie on opposite sides, so the centres are apart by the sum of their heights.
    auto centre_height = [&](int apex) {
      const Eigen::Vector3d r = s.x.col(apex) - a;
      const double p = r.dot(u), q = (r - p * u).norm();
      return (p * p + q * q - p * l) / (2 * q);
    };
    const double lstar = centre_height(h.c) + centre_height(h.d);
    sum += lstar * lstar;
  }
  return std::sqrt(3.0) * sum / (8 * M_PI * R * R);
}

}  // namespace

TEST(SphereBending, ShapeFactorIsTheTessellationsOwn) {
  // The icosahedron: 20 equilateral faces of side e = R / sin(2 pi / 5), so S is their area,
  // 20 (sqrt(3)/4) e^2, over 4 pi R^2 = 0.7620.
  const double R = 3270.0;
  const double e = R / std::sin(2 * M_PI / 5);
  EXPECT_NEAR(shape_factor(mesh::icosphere(0, R), R),
              20 * std::sqrt(3.0) / 4 * e * e / (4 * M_PI * R * R), 1e-12);
  // Level 6 (40,962 vertices): the study's S (cotangents) is the one computed here, and the
  // energy is S 8 pi kappa to the small-angle error, 9e-5 at this level (second order).
  const auto rows = studies::sphere_bending_table(core::Parameters{}, 6, 6, R);
  const double S = shape_factor(mesh::icosphere(6, R), R);
  std::printf("[ icosphere level 6 ] S = %.6f\n", S);
  EXPECT_NEAR(rows[0].shape_factor / S, 1.0, 1e-12);
  const double k = 200 * core::units::kBT, eight_pi_kappa = 4 * M_PI * k / std::sqrt(3.0);
  EXPECT_NEAR(rows[0].energy_pN_nm / (S * eight_pi_kappa), 1.0, 1e-4);
  // The icosphere's triangles are unequal: S is above the area ratio of its flat triangles
  // (which is below 1 by the chord error), by the spread of their circumcentre distances.
  const mesh::Surface l6 = mesh::icosphere(6, R);
  EXPECT_GT(S, mesh::total_area(l6.topology, l6.x) / (4 * M_PI * R * R) + 0.03);
}

TEST(SphereBending, IcosahedronEnergyIsExact) {
  // The icosahedron's 30 hinges all have cos theta = sqrt(5)/3 between adjacent faces, so
  // Eq. 4 gives exactly 30 k (1 - sqrt(5)/3).
  const auto rows = studies::sphere_bending_table(core::Parameters{}, 0, 0, 1000.0);
  const double k = 200 * core::units::kBT;
  EXPECT_NEAR(rows[0].energy_pN_nm, 30 * k * (1 - std::sqrt(5.0) / 3.0), 1e-9);
}
