#include "core/moduli.hpp"

#include <array>
#include <cmath>
#include <functional>
#include <variant>

#include "base/error.hpp"
#include "core/energy.hpp"
#include "core/kernels.hpp"
#include "core/link_laws.hpp"
#include "core/units.hpp"

namespace erythro::core {

namespace {

// The three link directions of the triangular lattice and the unit cell's two plaquettes.
const double kS3 = std::sqrt(3.0);

Vec3 in_plane(const Eigen::Matrix2d& F, double u, double v) {
  const Eigen::Vector2d y = F * Eigen::Vector2d(u, v);
  return {y[0], y[1], 0.0};
}

// f''(0) by central differences, Richardson-extrapolated from steps h and h/2 (error O(h^4)).
double second_derivative(const std::function<double(double)>& f, double h) {
  const double f0 = f(0.0);
  auto d2 = [&](double s) { return (f(s) - 2.0 * f0 + f(-s)) / (s * s); };
  return (4.0 * d2(0.5 * h) - d2(h)) / 3.0;
}

// d2f/dadb(0,0) by the four-point mixed difference, Richardson-extrapolated.
double mixed_derivative(const std::function<double(double, double)>& f, double h) {
  auto d = [&](double s) { return (f(s, s) - f(s, -s) - f(-s, s) + f(-s, -s)) / (4.0 * s * s); };
  return (4.0 * d(0.5 * h) - d(h)) / 3.0;
}

}  // namespace

double patch_energy_density(const Parameters& p, const Eigen::Matrix2d& F) {
  // One primitive cell of the periodic lattice (edge L0) holds three links (directions a1, a2,
  // a2 - a1) and two plaquettes; with a homogeneous F every cell is the same, so the density of
  // any n x n periodic patch is that of one cell. Each element is evaluated by its kernel on its
  // deformed (unwrapped) geometry.
  const double L0 = p.L0_nm;
  const double C = stress_free_Cq(p) * p.scale_plaquette;
  const Vec3 o = in_plane(F, 0, 0), a1 = in_plane(F, L0, 0),
             a2 = in_plane(F, 0.5 * L0, 0.5 * kS3 * L0),
             a12 = in_plane(F, 1.5 * L0, 0.5 * kS3 * L0);
  double e = 0;
  const bool feasible = std::visit(
      [&](const auto& w) {
        for (const Vec3& end : {a1, a2, Vec3(a2 - a1)}) {
          double v;
          Vec3 g;
          if (!kernels::link(w, o, end, v, g)) return false;
          e += v;
        }
        return true;
      },
      make_link_law(p).force_scaled(p.scale_wlc).variant());
  if (!feasible) return std::numeric_limits<double>::infinity();
  // Up plaquette (o, a1, a2) and down plaquette (a1, a1+a2, a2), counter-clockwise.
  e += kernels::plaquette_energy(C, p.q, 0.5 * kernels::area_normal(o, a1, a2).norm());
  e += kernels::plaquette_energy(C, p.q, 0.5 * kernels::area_normal(a1, a12, a2).norm());
  const double cell_area = 0.5 * kS3 * L0 * L0;
  return e / cell_area;
}

double hinge_energy_density(const Parameters& p, const Eigen::Matrix2d& c) {
  // For each link direction t (0, 60, 120 degrees) one hinge centred at the origin: link
  // from -t L0/2 to +t L0/2, apexes at +-d sqrt(3)/2 L0 (d = t turned by 90 degrees). To
  // second order in the curvature its energy is independent of where the hinge sits.
  const double L0 = p.L0_nm, k = p.k_bend_kBT * units::kBT * p.scale_bending;
  const double t0 = p.theta0_deg * units::rad_per_deg;
  auto lift = [&](const Eigen::Vector2d& u) { return Vec3(u[0], u[1], 0.5 * u.dot(c * u)); };
  double e = 0;
  for (int k_dir = 0; k_dir < 3; ++k_dir) {
    const double phi = k_dir * units::pi / 3.0;
    const Eigen::Vector2d t(std::cos(phi), std::sin(phi)), d(-std::sin(phi), std::cos(phi));
    const Vec3 xa = lift(-0.5 * L0 * t), xb = lift(0.5 * L0 * t);
    const Vec3 xc = lift(0.5 * kS3 * L0 * d), xd = lift(-0.5 * kS3 * L0 * d);
    // alpha = (a, b, c) and beta = (b, a, d) are counter-clockwise seen from +z.
    const auto ang = kernels::hinge_angle(xa, xb, xc, xd, kernels::area_normal(xa, xb, xc),
                                          kernels::area_normal(xb, xa, xd));
    double dE;
    e += kernels::hinge_bending(k, std::cos(t0), std::sin(t0), ang.cos_theta, ang.sin_theta, dE);
  }
  return e / (0.5 * kS3 * L0 * L0);  // three hinges per primitive cell
}

Moduli homogenized_moduli(const Parameters& p) {
  p.validate();
  if (p.scale_wlc != p.scale_plaquette)
    throw Error(
        "moduli: scale_wlc and scale_plaquette differ, so the network is not stress-free "
        "at L0 and its moduli are undefined");
  Moduli m;
  const double to_uN = units::uN_per_m_per_pN_per_nm, to_J = units::J_per_pN_nm;
  const double h = 1e-3;  // strain step; Richardson error ~h^4, rounding ~1e-16/h^2

  // Dilation F = e^eps I: W = W0 + 2 K eps^2. Pure shear F = diag(e^g, e^-g): W = W0 + 2 mu g^2.
  auto W = [&](double e1, double e2) {
    return patch_energy_density(p, Eigen::Vector2d(std::exp(e1), std::exp(e2)).asDiagonal());
  };
  const double K = second_derivative([&](double s) { return W(s, s); }, h) / 4.0;
  const double mu = second_derivative([&](double s) { return W(s, -s); }, h) / 4.0;
  // Uniaxial tension with the transverse direction free: from the stiffness in principal
  // logarithmic strains, W = C11 e1^2/2 + C12 e1 e2 + C22 e2^2/2, E = C11 - C12^2/C22 and
  // nu = C12/C22.
  const double C11 = second_derivative([&](double s) { return W(s, 0); }, h);
  const double C22 = second_derivative([&](double s) { return W(0, s); }, h);
  const double C12 = mixed_derivative(W, h);

  // Closed forms from the link law's V'(L0) and V''(L0), whatever the law.
  const kernels::AnyLinkLaw w = make_link_law(p).force_scaled(p.scale_wlc);
  const double V1 = w.tension(p.L0_nm) / p.L0_nm, V2 = w.stiffness(p.L0_nm);
  const double mu_cf = kS3 / 4.0 * (3.0 * V1 + V2);
  const double K_cf = kS3 / 2.0 * ((2.0 * p.q + 1.0) * V1 + V2);
  m.mu_uN_per_m = {mu * to_uN, mu_cf * to_uN};
  m.K_uN_per_m = {K * to_uN, K_cf * to_uN};
  m.E_uN_per_m = {(C11 - C12 * C12 / C22) * to_uN, 4.0 * K_cf * mu_cf / (K_cf + mu_cf) * to_uN};
  m.nu = {C12 / C22, (K_cf - mu_cf) / (K_cf + mu_cf)};

  // Bending: the energy density is kappa_c/2 (c1 + c2)^2 + kappa_g c1 c2. A cylinder
  // (c = diag(s, 0)) gives kappa_c/2 s^2, a sphere (c = s I) gives (2 kappa_c + kappa_g) s^2.
  const double hc = 1e-4 / p.L0_nm;  // curvature step: small angles between plaquettes
  const Eigen::Matrix2d cyl = Eigen::Vector2d(1, 0).asDiagonal();
  const Eigen::Matrix2d sph = Eigen::Matrix2d::Identity();
  const double e_cyl =
      second_derivative([&](double s) { return hinge_energy_density(p, s * cyl); }, hc) / 2;
  const double e_sph =
      second_derivative([&](double s) { return hinge_energy_density(p, s * sph); }, hc) / 2;
  const double kappa_c = 2.0 * e_cyl, kappa_g = e_sph - 2.0 * kappa_c;
  // About the flat state 1 - cos(theta - theta0) has curvature cos(theta0) in theta.
  const double kb =
      p.k_bend_kBT * units::kBT * p.scale_bending * std::cos(p.theta0_deg * units::rad_per_deg);
  m.kappa_c_J = {kappa_c * to_J, kS3 / 2.0 * kb * to_J};
  m.kappa_g_J = {kappa_g * to_J, -2.0 / kS3 * kb * to_J};
  m.kappa_J = {(kappa_c + 0.5 * kappa_g) * to_J, kb / (2.0 * kS3) * to_J};
  return m;
}

}  // namespace erythro::core
