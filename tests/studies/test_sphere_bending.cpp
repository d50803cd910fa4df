// Bending energy of spheres, Eq. 4 with theta0 = 0: equal to 8 pi kappa = 4 pi k_bend / sqrt(3)
// for equilateral triangles; icospheres converge to that value times the shape factor of their
// tessellation, and to the small-angle prediction for the mesh at hand at second order.
#include <gtest/gtest.h>

#include <cmath>

#include "core/units.hpp"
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

TEST(SphereBending, IcosphereShapeFactorIsAbout1037) {
  const auto rows = studies::sphere_bending_table(core::Parameters{}, 6, 6, 3270.0);
  const double k = 200 * core::units::kBT, eight_pi_kappa = 4 * M_PI * k / std::sqrt(3.0);
  EXPECT_NEAR(rows[0].shape_factor, 1.037, 0.001);
  EXPECT_NEAR(rows[0].energy_pN_nm / eight_pi_kappa, 1.037, 0.001);
}

TEST(SphereBending, IcosahedronEnergyIsExact) {
  // The icosahedron's 30 hinges all have cos theta = sqrt(5)/3 between adjacent faces, so
  // Eq. 4 gives exactly 30 k (1 - sqrt(5)/3).
  const auto rows = studies::sphere_bending_table(core::Parameters{}, 0, 0, 1000.0);
  const double k = 200 * core::units::kBT;
  EXPECT_NEAR(rows[0].energy_pN_nm, 30 * k * (1 - std::sqrt(5.0) / 3.0), 1e-9);
}
