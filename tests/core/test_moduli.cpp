// Homogenized moduli measured from the code's own kernels against the closed forms and the
// paper's published values (Li et al. 2005, text around Figs. 5 and 6).
#include <gtest/gtest.h>

#include <cmath>

#include "base/error.hpp"
#include "core/energy.hpp"
#include "core/moduli.hpp"

using erythro::core::homogenized_moduli;
using erythro::core::Moduli;
using erythro::core::Parameters;

namespace {
void expect_agree(const erythro::core::ModulusPair& m, double tol, const char* what) {
  EXPECT_NEAR(m.measured / m.closed_form, 1.0, tol)
      << what << ": measured " << m.measured << ", closed form " << m.closed_form;
}
void expect_all_agree(const Moduli& m, double tol) {
  expect_agree(m.mu_uN_per_m, tol, "mu");
  expect_agree(m.K_uN_per_m, tol, "K");
  expect_agree(m.E_uN_per_m, tol, "E");
  expect_agree(m.nu, tol, "nu");
  expect_agree(m.kappa_J, tol, "kappa");
  expect_agree(m.kappa_c_J, tol, "kappa_c");
  expect_agree(m.kappa_g_J, tol, "kappa_g");
}
}  // namespace

TEST(Moduli, TweezersSetReproducesPaper) {
  // Fig. 6: p = 0.1 L0 = 7.5 nm, k_bend = 200 kBT -> mu 8.3, K 16.6, E 22.1 uN/m, nu 1/3,
  // kappa 2.4e-19 J (the paper rounds; 2% tolerance).
  const Moduli m = homogenized_moduli(Parameters::tweezers());
  EXPECT_NEAR(m.mu_uN_per_m.measured / 8.3, 1.0, 0.02);
  EXPECT_NEAR(m.K_uN_per_m.measured / 16.6, 1.0, 0.02);
  EXPECT_NEAR(m.E_uN_per_m.measured / 22.1, 1.0, 0.02);
  EXPECT_NEAR(m.nu.measured, 1.0 / 3.0, 1e-6);
  EXPECT_NEAR(m.kappa_J.measured / 2.4e-19, 1.0, 0.02);
  expect_all_agree(m, 1e-6);
}

TEST(Moduli, DeflationSetReproducesPaper) {
  // Fig. 5: p = 0.075 L0 = 5.625 nm, k_bend = 69 kBT, theta0 = 0 -> mu 11, K 22, E 29 uN/m,
  // kappa 8.3e-20 J.
  const Moduli m = homogenized_moduli(Parameters::deflation());
  EXPECT_NEAR(m.mu_uN_per_m.measured / 11.0, 1.0, 0.02);
  EXPECT_NEAR(m.K_uN_per_m.measured / 22.0, 1.0, 0.02);
  EXPECT_NEAR(m.E_uN_per_m.measured / 29.0, 1.0, 0.02);
  EXPECT_NEAR(m.kappa_J.measured / 8.3e-20, 1.0, 0.02);
  expect_all_agree(m, 1e-6);
}

TEST(Moduli, QOtherThanOneBreaksKEqualsTwoMu) {
  // With q = 1, K = 2 mu (paper text after Eq. 7); a general q sets K independently.
  Parameters p;
  EXPECT_NEAR(
      homogenized_moduli(p).K_uN_per_m.closed_form / homogenized_moduli(p).mu_uN_per_m.closed_form,
      2.0, 1e-12);
  p.q = 2.0;
  const Moduli m = homogenized_moduli(p);
  expect_all_agree(m, 1e-6);
  EXPECT_GT(m.K_uN_per_m.measured / m.mu_uN_per_m.measured, 2.2);
}

TEST(Moduli, BendingModuliOfEq4) {
  // kappa_c = sqrt(3)/2 k_bend, kappa_g = -2/sqrt(3) k_bend, kappa = k_bend / (2 sqrt(3)).
  const Moduli m = homogenized_moduli(Parameters::tweezers());
  const double kb = 200 * 4.141947e-21 * std::cos(1.0 * M_PI / 180);  // theta0 = 1 degree
  EXPECT_NEAR(m.kappa_c_J.measured / (std::sqrt(3.0) / 2 * kb), 1.0, 1e-6);
  EXPECT_NEAR(m.kappa_g_J.measured / (-2 / std::sqrt(3.0) * kb), 1.0, 1e-6);
  EXPECT_NEAR(m.kappa_J.measured / (kb / (2 * std::sqrt(3.0))), 1.0, 1e-6);
}

TEST(Moduli, EquilateralNetworkAtL0IsStressFree) {
  // dW/dF = 0 at F = I: no dilational or shear stress in the reference lattice.
  const Parameters p;
  auto W = [&](double a, double b, double g) {
    Eigen::Matrix2d F;
    F << std::exp(a), g, 0, std::exp(b);
    return erythro::core::patch_energy_density(p, F);
  };
  const double h = 1e-5, K = homogenized_moduli(p).K_uN_per_m.closed_form / 1000.0;
  const double stress_xx = (W(h, 0, 0) - W(-h, 0, 0)) / (2 * h);
  const double stress_yy = (W(0, h, 0) - W(0, -h, 0)) / (2 * h);
  const double stress_xy = (W(0, 0, h) - W(0, 0, -h)) / (2 * h);
  // Relative to the stress a 1e-6 strain would cause.
  EXPECT_LT(std::abs(stress_xx), 1e-6 * K);
  EXPECT_LT(std::abs(stress_yy), 1e-6 * K);
  EXPECT_LT(std::abs(stress_xy), 1e-6 * K);
  // ...but a wrong C_q would leave a tension: doubling it changes the stress.
  Parameters wrong = p;
  wrong.scale_plaquette = 2.0;
  const double s2 =
      (erythro::core::patch_energy_density(wrong, Eigen::Matrix2d::Identity() * std::exp(h)) -
       erythro::core::patch_energy_density(wrong, Eigen::Matrix2d::Identity() * std::exp(-h))) /
      (2 * h);
  EXPECT_GT(std::abs(s2), 0.1 * K);
}

TEST(Moduli, ShearResponseIsIsotropic) {
  // Simple shear F = [[1, g], [0, 1]] gives W = W0 + mu g^2 / 2, the same mu as pure shear.
  const Parameters p;
  auto W = [&](double g) {
    Eigen::Matrix2d F;
    F << 1, g, 0, 1;
    return erythro::core::patch_energy_density(p, F);
  };
  const double h = 1e-3;
  const double d2 = (W(h) - 2 * W(0) + W(-h)) / (h * h);
  EXPECT_NEAR(d2 * 1000.0 / homogenized_moduli(p).mu_uN_per_m.closed_form, 1.0, 1e-5);
}

TEST(Moduli, RejectsUnequalInPlaneScales) {
  Parameters p;
  p.scale_wlc = 0.5;
  EXPECT_THROW(homogenized_moduli(p), erythro::Error);
}

TEST(Moduli, CoarseGrainingKeepsTheModuli) {
  // theta0 = 0: coarse-graining scales theta0 with L0 (below), and kappa goes as cos(theta0).
  Parameters fine = Parameters::tweezers();
  fine.theta0_deg = 0;
  const Moduli a = homogenized_moduli(fine);
  for (double L0 : {150.0, 300.0}) {
    const Moduli b = homogenized_moduli(fine.coarse_grained(L0));
    EXPECT_NEAR(b.mu_uN_per_m.measured / a.mu_uN_per_m.measured, 1.0, 1e-6) << L0;
    EXPECT_NEAR(b.K_uN_per_m.measured / a.K_uN_per_m.measured, 1.0, 1e-6) << L0;
    EXPECT_NEAR(b.kappa_J.measured / a.kappa_J.measured, 1.0, 1e-6) << L0;
  }
}

TEST(Moduli, CoarseGrainingKeepsTheConstraintsAndTheSpontaneousCurvature) {
  const Parameters fine = Parameters::tweezers();
  for (double L0 : {150.0, 300.0}) {
    const Parameters c = fine.coarse_grained(L0);
    const double s = L0 / fine.L0_nm;
    // Eqs. 2-3 are k kBT (dV)^2 / (2 L0^3 V) and k kBT (dA)^2 / (2 L0^2 A): the same stiffness
    // per volume and per area.
    EXPECT_NEAR(c.k_volume / std::pow(c.L0_nm, 3), fine.k_volume / std::pow(fine.L0_nm, 3),
                1e-12 * fine.k_volume / std::pow(fine.L0_nm, 3));
    EXPECT_NEAR(c.k_surface / (c.L0_nm * c.L0_nm), fine.k_surface / (fine.L0_nm * fine.L0_nm),
                1e-12 * fine.k_surface / (fine.L0_nm * fine.L0_nm));
    // The spontaneous curvature: both networks' plaquettes at rest on one sphere. Equilateral
    // plaquettes of side L inscribed in a sphere of radius R meet at the angle
    // 2 atan(r / sqrt(R^2 - L^2 / 3)), r = L / (2 sqrt 3) their inradius (the normals point
    // through their centres).
    auto radius = [](double L, double theta_deg) {
      const double r = L / (2 * std::sqrt(3.0)), t = std::tan(theta_deg * M_PI / 360);
      return std::sqrt(L * L / 3 + r * r / (t * t));
    };
    EXPECT_NEAR(radius(c.L0_nm, c.theta0_deg) / radius(fine.L0_nm, fine.theta0_deg), 1.0, 1e-12);
    // About s theta0 (small angles), a little more (the chords' centres sink into the sphere):
    // 0.04% at 2 degrees, 0.19% at 4.
    EXPECT_NEAR(c.theta0_deg / (s * fine.theta0_deg), 1.0, 3e-3);
    EXPECT_GT(c.theta0_deg, s * fine.theta0_deg);
  }
}
