// The tweezers study composed end to end (network, coarse-graining, reference, loads, solver,
// diameters), checked against numbers that do not come from the code. At small forces the ramp
// is linear elasticity about the relaxed cell, so
// - the elastic energy it stores is half the work of the dead load (Clapeyron's theorem), and
// - its compliance is that of an elastic spherical shell with the measured moduli (mu, K and
//   kappa_c of core::homogenized_moduli) under the paper's end loads, computed here by
//   spherical harmonics (and, without bending, in closed form by membrane theory).
// A wrong load scale, reference geometry, moduli, coarse-graining or diameter definition moves
// these numbers by far more than their tolerances.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "core/energy.hpp"
#include "core/moduli.hpp"
#include "core/units.hpp"
#include "studies/network.hpp"
#include "studies/tweezers.hpp"
#include "tests/temp_path.hpp"

using namespace erythro;

namespace {

constexpr double kPi = 3.14159265358979323846;

// ---- the elastic sphere under the paper's end loads ------------------------------------------
//
// Radius R, polar angle theta from +x, m = cos theta. The N+- = 0.05 N junctions nearest the
// poles carry +-F/N+- along x; junctions spread evenly over the area make that a traction
// +-t e_x on the polar caps |m| > c, 1 - c = 0.1 (5% of the area each), t = F / (2 pi R^2
// (1 - c)). With e_x = m n - sin theta e_theta its normal part is p_r = t |m| on both caps
// and its tangential part, a gradient grad chi, has chi(theta) = R int_0^theta p_theta: chi =
// -t R (1 - m) on the north cap, -t R (1 - c) between the caps, -t R (1 + m) on the south.
//
// Linear shell on a sphere: displacement w n + grad psi (axisymmetric, so poloidal), strain
// e = grad grad psi + (w/R) I, curvature change tr b = -(lap w + 2w/R^2); energy
// int [K/2 tr(e)^2 + mu |dev e|^2 + kappa_c/2 tr(b)^2] dA plus the constraints k_A dA^2/2 and
// k_V dV^2/2, k_A = k_surface kBT/(L0^2 A_t), k_V = k_volume kBT/(L0^3 V_t) (Eqs. 2-3; the
// Gaussian term integrates to a constant by Gauss-Bonnet). In Legendre modes w = sum w_l P_l,
// psi = sum psi_l P_l (lap P_l = -L P_l / R^2, L = l(l+1)), using int |grad grad psi|^2 =
// int [(lap psi)^2 - |grad psi|^2 / R^2] on the sphere, each mode l >= 2 decouples:
//   E_l / N_l = 1/2 [A w^2 + 2B w psi + C psi^2] - a_l w - (L/R^2) chi_l psi,
//   A = 4K/R^2 + kappa_c (L - 2)^2 / R^4,  B = -2 K L / R^3,  C = (K L^2 + mu L (L - 2)) / R^4,
// N_l = 4 pi R^2 / (2l + 1), a_l and chi_l the Legendre coefficients of p_r and chi. l = 0 is the
// breathing mode (dA = 8 pi R w_0, dV = 4 pi R^2 w_0): A_0 = 4K/R^2 + 16 pi k_A + 4 pi R^2 k_V.
// The loads are mirror symmetric, so only even l enter (l = 1, the translation, does not).
// The load's work-conjugate is the separation of the loaded sets' mean x, y = u . x with u the
// unit loads; F dy = sum_l N_l (a_l w_l + (L/R^2) chi_l psi_l). The poles move by w(0) =
// sum w_l, so the axial diameter by dD = 2 sum w_l.
struct Compliance {
  double bead_nm_per_pN, axial_nm_per_pN;
};

struct Shell {
  double R, mu, K, kappa_c, k_A, k_V;  // nm, pN/nm, pN/nm, pN nm, pN/nm^3, pN/nm^5
};

Compliance spherical_harmonics(const Shell& s, int l_max = 300) {
  const double c = 0.9, F = 1, R = s.R, t = F / (2 * kPi * R * R * (1 - c));
  // Legendre coefficients by the midpoint rule on 2e5 cells, c on a cell boundary.
  const int cells = 200000;
  std::vector<double> a(l_max + 1, 0.0), chi(l_max + 1, 0.0);
  for (int i = 0; i < cells; ++i) {
    const double m = -1 + (i + 0.5) * 2.0 / cells, dm = 2.0 / cells;
    const double pr = std::abs(m) > c ? t * std::abs(m) : 0.0;
    const double x = m > c ? -t * R * (1 - m) : m < -c ? -t * R * (1 + m) : -t * R * (1 - c);
    double p0 = 1, p1 = m;
    for (int l = 0; l <= l_max; ++l) {
      double P = p0;
      if (l == 1) P = p1;
      if (l >= 2) {
        P = ((2 * l - 1) * m * p1 - (l - 1) * p0) / l;
        p0 = p1, p1 = P;
      }
      a[l] += (l + 0.5) * pr * P * dm;
      chi[l] += (l + 0.5) * x * P * dm;
    }
  }
  double work = 0, pole = 0;
  for (int l = 0; l <= l_max; l += 2) {
    const double N = 4 * kPi * R * R / (2 * l + 1), L = l * (l + 1.0), R2 = R * R, R4 = R2 * R2;
    if (l == 0) {
      const double w = a[0] / (4 * s.K / R2 + 16 * kPi * s.k_A + 4 * kPi * R2 * s.k_V);
      work += N * a[0] * w, pole += w;
      continue;
    }
    const double A = 4 * s.K / R2 + s.kappa_c * (L - 2) * (L - 2) / R4;
    const double B = -2 * s.K * L / (R2 * R);
    const double C = (s.K * L * L + s.mu * L * (L - 2)) / R4;
    const double cp = chi[l] * L / R2, det = A * C - B * B;
    const double w = (C * a[l] - B * cp) / det, psi = (A * cp - B * a[l]) / det;
    work += N * (a[l] * w + cp * psi), pole += w;
  }
  return {work / (F * F), 2 * pole / F};
}

// Without bending, membrane statics alone fix the tensions (shells of revolution under
// axisymmetric loads are statically determinate): the cap above theta in equilibrium along x,
// and (N_theta + N_phi)/R = p_r + dp, give N_theta - N_phi = 2f outside the caps, f = F / (2 pi R
// sin^2 theta). By Clapeyron, F dy = 2U with U = int (N_theta - N_phi)^2 / (8 mu) + (N_theta +
// N_phi)^2 / (8K) dA (the constraints keep the area, which leaves an isotropic tension -t R
// (1 - c^2)/4 inside and out):
//   dy/F = [I/pi + J / (4 pi (1 - c)^2)] / mu + T / (4 pi (1 - c)^2 K),
//   I = int_{theta_c}^{pi/2} dtheta / sin^3 = c / (2 (1 - c^2)) - ln((1 - c)/(1 + c)) / 4,
//   J = int_c^1 (2/(1 + u) - u)^2 du,   T = 4 s^2 c + ((1 - 2s)^3 - (c - 2s)^3)/3, s = (1 - c^2)/4:
// 1.318 / mu for K = 2 mu, whatever R. A check of the mode sum above (kappa_c = 0).
double membrane_bead_compliance(double mu, double K) {
  const double c = 0.9, s = (1 - c * c) / 4;
  const double I = c / (2 * (1 - c * c)) - std::log((1 - c) / (1 + c)) / 4;
  auto J_at = [](double u) { return -4 / (1 + u) - 4 * u + 4 * std::log(1 + u) + u * u * u / 3; };
  const double J = J_at(1) - J_at(c);
  const double T = 4 * s * s * c + (std::pow(1 - 2 * s, 3) - std::pow(c - 2 * s, 3)) / 3;
  return (I / kPi + J / (4 * kPi * (1 - c) * (1 - c))) / mu + T / (4 * kPi * (1 - c) * (1 - c) * K);
}

// ---- the ramp, as `erythro stretch` composes it -----------------------------------------------

struct Ramp {
  studies::StartNetwork start;
  core::Parameters params;
  studies::RampResult result;
};

// `erythro stretch --level 3 --vertices 642 --shape sphere --force-max F --steps 2 --snapshots
// 0,F/2,F --residual 1e-9` as studies/cmd_stretch.cpp composes it: the generated network, the
// per-link reference (stress-free where it starts), the parameters coarse-grained by the rule.
Ramp ramp(double force_pN, const std::string& dir) {
  Ramp r;
  studies::NetworkSpec spec;
  spec.level = 3;
  spec.vertices = 642;
  spec.shape = "sphere";
  r.params = core::Parameters::tweezers();
  r.params.reference = core::Reference::per_link;
  r.start = studies::make_network(spec, r.params.L0_nm);
  if (r.start.coarse_grain) r.params = r.params.coarse_grained(r.start.mean_link_nm);
  studies::RampSettings rs;
  rs.force_max_pN = force_pN;
  rs.steps = 2;
  rs.snapshots_pN = {0, force_pN / 2, force_pN};
  rs.relax.tolerances.residual_rms_pN = 1e-9;
  rs.progress = false;
  std::filesystem::create_directories(dir);
  r.result = studies::tweezers_ramp(r.start.surface, r.start.reference, r.params, rs, dir);
  return r;
}

}  // namespace

TEST(Composition, TheShellModeSumWithoutBendingIsMembraneTheory) {
  // Two derivations of the same limit: the l <= 300 mode sum converges to the closed form.
  const double mu = 8.3e-3, K = 16.6e-3;
  const Compliance m = spherical_harmonics({3270, mu, K, 0.0, 1e-10, 1e-15});
  const double closed = membrane_bead_compliance(mu, K);
  EXPECT_NEAR(closed * mu, 1.318, 1e-3);
  EXPECT_NEAR(m.bead_nm_per_pN / closed, 1.0, 0.01);
}

TEST(Composition, SmallLoadsStoreHalfTheirWorkWithTheShellsCompliance) {
  // 0.05 and 0.1 pN: strains of 1e-3. A sphere with its area and volume both held cannot
  // change shape at second order (it is the isoperimetric optimum), so its response stiffens
  // once dR/R ~ sqrt(K / (k_V R^4)), a few percent (1 pN); 0.1 pN stays far below.
  const double F = 0.1;
  const Ramp r = ramp(F, test_support::temp_path("ramp"));
  ASSERT_TRUE(r.result.converged);
  ASSERT_EQ(r.result.snapshots.size(), 3u);
  // 642 junctions on the cell's sphere: links of ~540 nm, so coarse-grained to them.
  EXPECT_TRUE(r.start.coarse_grain);
  EXPECT_NEAR(r.params.L0_nm, r.start.mean_link_nm, 1e-9);
  const mesh::Topology& top = r.start.surface.topology;
  const core::Energy elastic(top, r.params, r.start.reference);  // Eq. 1 without the loads
  const auto unit = core::tweezers_loads(r.start.surface.x, 1.0);
  auto bead = [&](const mesh::Points& x) {  // u . x: the loaded sets' mean x, apart
    double y = 0;
    for (const auto& l : unit) y += l.force.x() * x(0, l.vertex);
    return y;
  };
  // The loaded sets' centres are not quite on one line along x at F = 0 (the caps are sets of
  // junctions), so the couple turns the cell, a free rigid motion, until they are: by 0.013 rad
  // here. That turn does work on the load but stores no energy, and it happens at any F > 0, so
  // the elastic response is measured from the F = 0 shape turned that way, where u . x is the
  // centres' distance |c+ - c-|.
  const mesh::Points& relaxed = r.result.snapshots.at(0.0);
  Eigen::Vector3d apart = Eigen::Vector3d::Zero();
  for (const auto& l : unit) apart += l.force.x() * relaxed.col(l.vertex);
  const mesh::Points x0 =
      Eigen::Quaterniond::FromTwoVectors(apart, Eigen::Vector3d::UnitX()).toRotationMatrix() *
      relaxed;
  const double E0 = elastic.evaluate(x0).total(), y0 = bead(x0);
  const double D0 = studies::tweezers_diameters(x0, unit).axial_um * 1e3;

  // The shell with the measured moduli, the constraints' stiffness and the cell's radius.
  const core::Moduli m = core::homogenized_moduli(r.params);
  const double kBT = core::units::kBT, L0 = r.params.L0_nm;
  const double R = (x0.colwise() - x0.rowwise().mean()).colwise().norm().mean();
  const Shell shell{R,
                    m.mu_uN_per_m.measured * 1e-3,
                    m.K_uN_per_m.measured * 1e-3,
                    m.kappa_c_J.measured * 1e21,
                    r.params.k_surface * kBT / (L0 * L0 * elastic.area_desired()),
                    r.params.k_volume * kBT / (L0 * L0 * L0 * elastic.volume_desired())};
  const Compliance want = spherical_harmonics(shell);
  // Coarse-grained to 540 nm links, the parameters keep the paper's moduli (Fig. 6: mu = 8.3,
  // K = 16.6 uN/m; the paper rounds 8.303 and 16.606).
  EXPECT_NEAR(m.mu_uN_per_m.measured, 8.3, 0.01);
  EXPECT_NEAR(m.K_uN_per_m.measured, 16.6, 0.02);

  double ratio[3] = {}, bead_c[3] = {}, axial_c[3] = {};
  for (int k = 1; k <= 2; ++k) {
    const double f = F * k / 2;
    const mesh::Points& x = r.result.snapshots.at(f);
    const double work = f * (bead(x) - y0);  // the dead load's work from x0
    ratio[k] = (elastic.evaluate(x).total() - E0) / (0.5 * work);
    bead_c[k] = (bead(x) - y0) / f;
    axial_c[k] = (r.result.curve[k].axial_um * 1e3 - D0) / f;
    std::printf(
        "[ F = %g pN ] dE / (W/2) = %.6f; dy/F = %.2f nm/pN, dD/F = %.2f nm/pN "
        "(shell %.2f, %.2f)\n",
        f, ratio[k], bead_c[k], axial_c[k], want.bead_nm_per_pN, want.axial_nm_per_pN);
  }
  // Clapeyron: dE = W/2 (1 + O(F)): at 0.05 pN to 1e-3 (measured 5e-4), and the O(F) term
  // removed (2 r(F/2) - r(F)), to 1e-4 (measured 2e-5).
  EXPECT_NEAR(ratio[1], 1.0, 1e-3);
  EXPECT_NEAR(2 * ratio[1] - ratio[2], 1.0, 1e-4);
  // Linear: the compliance at F/2 and F agree to 1% (measured 0.15%).
  EXPECT_NEAR(bead_c[2] / bead_c[1], 1.0, 0.01);
  EXPECT_NEAR(axial_c[2] / axial_c[1], 1.0, 0.01);
  // The shell: 97.5 and 128.1 nm/pN for the tweezers set on the relaxed 3.26 um sphere. The
  // network is 3.6% and 4.3% stiffer (93.96 and 122.6 nm/pN), the same to 0.1% on 642, 2,562
  // and 10,242 vertices, so not its resolution: its tessellation's bending is 3.7% stiffer on a
  // sphere than the equilateral lattice's kappa_c (tests/studies/test_sphere_bending.cpp), which
  // accounts for most of it. Without bending the shell would give 158.7 nm/pN, at 10x the
  // bending 50; with the loads per junction F instead of F/N+ the response would be 32 times
  // larger; the two diameters differ by 30%, the transverse one is not the axial.
  EXPECT_NEAR(bead_c[1] / want.bead_nm_per_pN, 1.0, 0.06);
  EXPECT_NEAR(axial_c[1] / want.axial_nm_per_pN, 1.0, 0.06);
}
