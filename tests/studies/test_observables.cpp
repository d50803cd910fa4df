// The observables the tweezers study reports, on inputs whose answers are known by hand: the
// paper's diameters (Figs. 6-8) on an ellipsoid with three unequal axes, turned and shifted so
// that each plausible misreading of the definitions gives another number, and the comparison
// statistics with an experiment on a hand-made curve.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/energy.hpp"
#include "studies/experiment.hpp"
#include "studies/tweezers.hpp"
#include "tests/temp_path.hpp"

using namespace erythro;
using studies::TweezersPoint;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double a = 5000, b = 3000, c = 1200;  // semi-axes along x, y, z (nm)
constexpr int kLat = 22, kLon = 16;

// Points of the ellipsoid x^2/a^2 + y^2/b^2 + z^2/c^2 = 1 at the parametric angles theta_i =
// pi i / 22 (from +x), phi_j = 2 pi j / 16 (from +y towards +z), and the two poles: 338 points,
// symmetric under x -> -x and under (y, z) -> (-y, -z), so their mean is the origin. The paper's
// 5% of 338 is 17 = the pole and the first ring of 16: the loaded sets are whole rings, and every
// maximum below is at a known point. Ring 11 (theta = pi/2) holds (0, +-b, 0) and (0, 0, +-c).
mesh::Points ellipsoid() {
  mesh::Points x(3, 2 + (kLat - 1) * kLon);
  int n = 0;
  x.col(n++) = Eigen::Vector3d(a, 0, 0);
  for (int i = 1; i < kLat; ++i)
    for (int j = 0; j < kLon; ++j) {
      const double t = kPi * i / kLat, p = 2 * kPi * j / kLon;
      x.col(n++) = Eigen::Vector3d(a * std::cos(t), b * std::sin(t) * std::cos(p),
                                   c * std::sin(t) * std::sin(p));
    }
  x.col(n++) = Eigen::Vector3d(-a, 0, 0);
  return x;
}

mesh::Points moved(const mesh::Points& x, const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  return (R * x).colwise() + t;
}

}  // namespace

TEST(TweezersDiameters, LoadedSetsAreThePoleAndTheFirstRingAtEachEnd) {
  const mesh::Points x = ellipsoid();
  ASSERT_EQ(x.cols(), 338);
  const auto loads = core::tweezers_loads(x, 34.0);
  ASSERT_EQ(loads.size(), 34u);  // lround(0.05 * 338) = 17 per end
  for (const auto& l : loads) {
    // +F/N+ on the +x end, -F/N- on the other: 34 pN / 17 = 2 pN each, along x only.
    EXPECT_DOUBLE_EQ(std::abs(l.force.x()), 2.0);
    EXPECT_EQ(l.force.y(), 0.0);
    EXPECT_EQ(l.force.z(), 0.0);
    // The pole or ring 1 (x = a cos(pi/22)) at the end its force pulls towards.
    EXPECT_GE(x(0, l.vertex) * l.force.x(), 2.0 * a * std::cos(kPi / kLat) - 1e-9);
  }
}

TEST(TweezersDiameters, AxialIsTheLoadedEndsAndTransverseIsAboutTheCentreOfMass) {
  const mesh::Points start = ellipsoid();
  const auto loads = core::tweezers_loads(start, 10.0);
  // Turned by 35 degrees about the stretch axis x and shifted off the origin in all three
  // directions. The definitions (paper, "Optical tweezers stretching"): axial = |x_max(N+) -
  // x_min(N-)| = 2a, since a turn about x keeps every x and the poles are loaded; transverse =
  // 2 max sqrt(y^2 + z^2) with the origin at the centre of mass = 2b, the largest distance of the
  // ellipsoid from its x axis (at (0, +-b, 0)). Misreadings give other numbers: about the
  // coordinate origin, 2 (b + |t_yz|) ~ 7.04 um; 2 max|y - y_c|, 2 sqrt(b^2 cos^2 35 + c^2 sin^2
  // 35) = 5.10 um; the loaded rings' centres, 2 a (1 + 16 cos(pi/22)) / 17 = 9.90 um.
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(35 * kPi / 180, Eigen::Vector3d::UnitX()).matrix();
  const Eigen::Vector3d shift(700, -450, 260);
  const studies::Diameters d = studies::tweezers_diameters(moved(start, turn, shift), loads);
  EXPECT_NEAR(d.axial_um, 2 * a * 1e-3, 1e-12);
  EXPECT_NEAR(d.transverse_um, 2 * b * 1e-3, 1e-9);
}

TEST(TweezersDiameters, AxialTakesTheLoadedVerticesNotTheWholeShape) {
  // The loads are chosen on the start; the cell then turns by 20 degrees about z (the long axis
  // tilts in the xy plane). The largest x among N+ is then on ring 1 at phi = pi, (a cos t1,
  // -b sin t1, 0) -> x' = a cos t1 cos 20 + b sin t1 sin 20 (t1 = pi/22), beyond the pole's
  // a cos 20; by symmetry the smallest x among N- is its mirror. The whole shape reaches further,
  // to sqrt(a^2 cos^2 20 + b^2 sin^2 20): 9.619 um against 9.593 um for the loaded ends.
  const mesh::Points start = ellipsoid();
  const auto loads = core::tweezers_loads(start, 10.0);
  const double psi = 20 * kPi / 180, t1 = kPi / kLat;
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).matrix();
  const studies::Diameters d =
      studies::tweezers_diameters(moved(start, turn, Eigen::Vector3d(-300, 80, 40)), loads);
  const double ends = 2 * (a * std::cos(t1) * std::cos(psi) + b * std::sin(t1) * std::sin(psi));
  const double whole = 2 * std::hypot(a * std::cos(psi), b * std::sin(psi));
  EXPECT_NEAR(d.axial_um, ends * 1e-3, 1e-12);
  EXPECT_GT(whole - ends, 20.0);  // nm: the two definitions are told apart
}

TEST(TweezersDiameters, SignOfTheLoadsTellsTheEndsApart) {
  // With the forces reversed (N+ on the -x end), |x_max(N+) - x_min(N-)| is the distance between
  // the inner edges of the two loaded sets: ring 1 at x = -a cos t1 and its mirror, so
  // 2 a cos t1 -- not 2a.
  const mesh::Points start = ellipsoid();
  auto loads = core::tweezers_loads(start, 10.0);
  for (auto& l : loads) l.force = -l.force;
  const studies::Diameters d = studies::tweezers_diameters(start, loads);
  EXPECT_NEAR(d.axial_um, 2 * a * std::cos(kPi / kLat) * 1e-3, 1e-12);
}

TEST(ExperimentComparison, StatisticsOfAHandMadeCurve) {
  // The model curve is piecewise linear; at the experimental forces 0, 50 and 150 pN it gives
  // axial 7, 9.5, 13 and transverse 7, 6, 4.5 um. 250 pN is beyond the ramp and not compared.
  const std::vector<TweezersPoint> model = {
      {0, 7, 0, 7, 0}, {100, 12, 0, 5, 0}, {200, 14, 0, 4, 0}};
  const std::vector<TweezersPoint> exp = {
      {0, 7.5, 0.2, 6.5, 1.0}, {50, 10, 1.0, 6, 0.5}, {150, 13.5, 0.4, 4, 0.5}, {250, 15, 1, 4, 1}};
  const std::string dir = test_support::process_temp_dir().string();
  const nlohmann::json j = studies::compare_with_experiment(model, exp, "hand.csv", dir, false);
  // Differences model - experiment: axial -0.5, -0.5, -0.5; transverse +0.5, 0, +0.5.
  EXPECT_EQ(j["compared_points"], 3);
  EXPECT_NEAR(j["rms_axial_diff_um"].get<double>(), 0.5, 1e-15);
  EXPECT_NEAR(j["rms_transverse_diff_um"].get<double>(), std::sqrt(0.5 / 3), 1e-15);
  EXPECT_NEAR(j["mean_axial_rel_error"].get<double>(), (0.5 / 7.5 + 0.5 / 10 + 0.5 / 13.5) / 3,
              1e-15);
  EXPECT_NEAR(j["mean_transverse_rel_error"].get<double>(), (0.5 / 6.5 + 0 + 0.5 / 4) / 3, 1e-15);
  // Within the bars (|diff| <= bar): axial only at 50 pN (0.5 <= 1; not 0.5 > 0.2, 0.5 > 0.4);
  // transverse at all three, 150 pN exactly on its bar.
  EXPECT_EQ(j["axial_within_error_bars"], 1);
  EXPECT_EQ(j["transverse_within_error_bars"], 3);
  ASSERT_EQ(j["points"].size(), 3u);
  EXPECT_EQ(j["points"][1]["force_pN"].get<double>(), 50.0);
  EXPECT_EQ(j["points"][1]["axial_model_um"].get<double>(), 9.5);
  EXPECT_EQ(j["points"][2]["transverse_diff_um"].get<double>(), 0.5);
  // experiment.csv: the header and one row per compared point, the 50 pN row exactly.
  std::ifstream in(dir + "/experiment.csv");
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[2], "50,10,1,9.5,-0.5,6,0.5,6,0");
}
