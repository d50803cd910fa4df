// Shape observables of the studies: cross sections, the shape metrics and the discocyte /
// stomatocyte classification, on analytic shapes whose answers are known.
#include <gtest/gtest.h>

#include <cmath>

#include "mesh/generators.hpp"
#include "studies/deflation.hpp"
#include "studies/relax.hpp"
#include "studies/tweezers.hpp"

namespace {

using namespace erythro;

constexpr double kPi = 3.14159265358979323846;

// The biconcave Eq. 14 disc (axis y) on a level-5 icosphere, by equal areas.
mesh::Surface biconcave() {
  return mesh::map_equal_area(mesh::icosphere(5, 3270.0), mesh::Eq14Surface::biconcave());
}

TEST(CrossSection, OfASphereIsAGreatCircle) {
  const double R = 3270.0;
  const mesh::Surface s = mesh::icosphere(5, R);
  const auto segs = studies::cross_section(s, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(),
                                           Eigen::Vector3d::UnitX());
  double length = 0, rmin = 1e300, rmax = 0;
  for (const auto& g : segs) {
    length += (g[1] - g[0]).norm();
    for (const auto& p : g) rmin = std::min(rmin, p.norm()), rmax = std::max(rmax, p.norm());
  }
  // The polygon of a level-5 icosphere (links ~ 110 nm) lies within 0.1% inside the sphere and
  // its length is that of the great circle within the same.
  EXPECT_LE(rmax, R * (1 + 1e-12));
  EXPECT_GT(rmin, R * 0.999);
  EXPECT_NEAR(length, 2 * kPi * R, 2 * kPi * R * 1e-3);
}

TEST(ShapeMetrics, OfTheBiconcaveDiscAreThoseOfEq14) {
  const mesh::Surface s = biconcave();
  const mesh::Eq14Surface e = mesh::Eq14Surface::biconcave();
  const studies::ShapeMetrics m = studies::shape_metrics(s.topology, s.x);
  double hmax = 0;
  for (int i = 0; i <= 4000; ++i) hmax = std::max(hmax, e.half_thickness(e.R * i / 4000.0));
  EXPECT_NEAR(m.diameter_um, 2 * e.R * 1e-3, 0.01);
  EXPECT_NEAR(m.thickness_um, 2 * hmax * 1e-3, 0.01);
  // The centre line crosses the two sheets at +-y(0).
  EXPECT_EQ(m.center_crossings, 2);
  EXPECT_NEAR(m.center_thickness_um, 2 * e.half_thickness(0) * 1e-3, 0.01);
  EXPECT_NEAR(m.dimple_asymmetry, 0.0, 0.02);
  EXPECT_STREQ(studies::classify_shape(m), "discocyte");
}

TEST(ShapeMetrics, ClassifyASphereAndACup) {
  const mesh::Surface sphere = mesh::icosphere(4, 3270.0);
  const studies::ShapeMetrics ms = studies::shape_metrics(sphere.topology, sphere.x);
  EXPECT_NEAR(ms.center_thickness_um, ms.thickness_um, 1e-3);
  EXPECT_STREQ(studies::classify_shape(ms), "other");  // no dimple
  // A cup: the biconcave disc with both sheets pushed down at the centre by a bowl
  // -d (1 - r^2/R^2), d = the disc's centre half-thickness plus its largest: the top sheet is
  // dimpled, the bottom one bulges and is the lowest point.
  mesh::Surface cup = biconcave();
  const mesh::Eq14Surface e = mesh::Eq14Surface::biconcave();
  const double d = 1300.0;
  for (int v = 0; v < cup.x.cols(); ++v) {
    const double r2 = cup.x(0, v) * cup.x(0, v) + cup.x(2, v) * cup.x(2, v);
    cup.x(1, v) -= d * std::max(0.0, 1 - r2 / (e.R * e.R));
  }
  const studies::ShapeMetrics mc = studies::shape_metrics(cup.topology, cup.x);
  EXPECT_EQ(mc.center_crossings, 2);
  EXPECT_GT(mc.dimple_asymmetry, 0.6);  // the biconcave disc: 0
  EXPECT_STREQ(studies::classify_shape(mc), "stomatocyte");
  // Turned upside down it is the same cup.
  mesh::Surface flipped = cup;
  flipped.x.row(1) *= -1;
  flipped.x.row(2) *= -1;  // a rotation by pi about x keeps the orientation
  const studies::ShapeMetrics mf = studies::shape_metrics(flipped.topology, flipped.x);
  EXPECT_NEAR(mf.dimple_asymmetry, mc.dimple_asymmetry, 1e-9);
  EXPECT_STREQ(studies::classify_shape(mf), "stomatocyte");
}

TEST(TweezersDiameters, OfTheBiconcaveDiscAlongAndAcrossX) {
  const mesh::Surface s = biconcave();
  const auto loads = core::tweezers_loads(s.x, 1.0);
  const studies::Diameters d = studies::tweezers_diameters(s.x, loads);
  const mesh::Eq14Surface e = mesh::Eq14Surface::biconcave();
  // Axial: the rim's extent along x; transverse: 2 max sqrt(y^2 + z^2) = the disc's diameter
  // too (the rim at z = +-R).
  EXPECT_NEAR(d.axial_um, 2 * e.R * 1e-3, 0.01);
  EXPECT_NEAR(d.transverse_um, 2 * e.R * 1e-3, 0.01);
}

}  // namespace
