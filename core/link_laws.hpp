#pragma once
// Spectrin link laws V(L), chosen by Parameters::link_law. The paper uses the worm-like chain
// (Eqs. 8-9, kernels::Wlc) and notes after Fig. 8 that "the present formulation allows easy
// replacement of the WLC relation Eq. 8 by any other single-molecule force-displacement
// response". Each law is one kernel: eval(L, tension, stiffness*) returns V(L) and dV/dL, and
// d2V/dL2 when asked, from the same expressions, for 0 <= L < max_length(); beyond that the
// energy is +infinity (infeasible) and callers must not evaluate. Every law also offers the two
// rescalings the network needs (each returns a law of the same kind):
//   force_scaled(a):      V -> a V           (Parameters::scale_wlc)
//   extension_scaled(s):  V -> s V(L/s), so f(L) -> f(L/s)   (per-link reference lengths)
// Units: lengths nm, forces pN, energies pN nm, stiffnesses pN/nm.
#include <cmath>
#include <memory>
#include <variant>

#include "core/kernels.hpp"
#include "core/link_table.hpp"
#include "core/parameters.hpp"

namespace erythro::core::kernels {

// Finitely extensible nonlinear elastic spring (FENE; Warner 1972, Bird et al., "Dynamics of
// polymeric liquids" vol. 2):
//   V = -(k/2) Lmax^2 ln(1 - x^2),  dV/dL = k L / (1 - x^2),  d2V/dL2 = k (1 + x^2)/(1 - x^2)^2,
// x = L/Lmax. Linear (Hookean, spring constant k) at small L and, like the WLC, divergent at Lmax.
struct Fene {
  double k;     // pN/nm
  double lmax;  // nm
  double eval(double L, double& tension, double* stiffness = nullptr) const {
    const double x = L / lmax, x2 = x * x, r = 1.0 / (1.0 - x2);
    tension = k * L * r;
    if (stiffness) *stiffness = k * (1.0 + x2) * r * r;
    return -0.5 * k * lmax * lmax * std::log1p(-x2);  // log1p: accurate at small x
  }
  double max_length() const { return lmax; }
  Coefficients coefficients() const { return {k, lmax}; }
  // df/dk = L/(1 - x^2), df/dLmax = -2 k L x^2 / (Lmax (1 - x^2)^2).
  Coefficients tension_gradient(double L) const {
    const double x = L / lmax, r = 1.0 / (1.0 - x * x);
    return {L * r, -2.0 * k * L * x * x * r * r / lmax};
  }
  // V = k Lmax^2 psi(L/Lmax): dV/dk = V/k, dV/dLmax = (2 V - f L)/Lmax.
  Coefficients energy_gradient(double L) const {
    double f1;
    const double V1 = Fene{1.0, lmax}.eval(L, f1);  // per unit k (which may be 0)
    return {V1, k * (2.0 * V1 - f1 * L) / lmax};
  }
  Fene force_scaled(double a) const { return {a * k, lmax}; }
  // s V(L/s) = -(k/s)/2 (s Lmax)^2 ln(1 - (L/(s Lmax))^2).
  Fene extension_scaled(double s) const { return {k / s, s * lmax}; }
};

// WLC plus an enthalpic stiffening that starts at L_h = x_h Lmax (Li et al. 2005, discussion of
// Fig. 8: the homogenized WLC sheet "indeed hardens, but at above 50% tensile strain and comes
// too late"; "some enthalpic contributions may be necessary to initiate the hardening response
// earlier"; Mills et al. 2004 needed a third-order hyperelastic law for that hardening):
//   V = V_WLC + (kBT/p) beta Lmax y^n / n,   y = max(0, x - x_h),  x = L/Lmax,
//   dV/dL = dV_WLC/dL + (kBT/p) beta y^(n-1),  d2V/dL2 = d2V_WLC/dL2 + (kBT/p) beta (n-1)
//   y^(n-2)/Lmax.
// The added force is in the WLC's own unit kBT/p, so beta is dimensionless and the law transforms
// like the WLC (coarse-graining, per-link references). For n >= 3 the term and its first two
// derivatives vanish at L_h, so V is C2 there (C(n-1) in general); with L_h >= L0 it leaves the
// stress-free C_q and the small-strain moduli exactly those of the WLC and only stiffens the
// large-strain response. (Spectrin's domain unfolding, Rief et al. 1999, softens instead; a
// tabulated law can represent it.)
struct WlcHardening {
  Wlc wlc;
  double amplitude;  // (kBT/p) beta, pN
  double x_h;        // L_h / Lmax
  int n;             // exponent, >= 3
  double eval(double L, double& tension, double* stiffness = nullptr) const {
    double V = wlc.eval(L, tension, stiffness);
    const double y = L / wlc.lmax - x_h;
    if (y > 0) {
      double yn2 = 1.0;  // y^(n-2): n is a small integer
      for (int j = 2; j < n; ++j) yn2 *= y;
      const double yn1 = yn2 * y;
      V += amplitude * wlc.lmax * yn1 * y / n;
      tension += amplitude * yn1;
      if (stiffness) *stiffness += amplitude * (n - 1) * yn2 / wlc.lmax;
    }
    return V;
  }
  double max_length() const { return wlc.lmax; }
  Coefficients coefficients() const {
    return {wlc.kBT_over_p, wlc.lmax, amplitude, x_h, static_cast<double>(n)};
  }
  // The WLC's two, then with y = L/Lmax - x_h > 0: d/dLmax of A y^(n-1) is -A (n-1) y^(n-2)
  // L/Lmax^2; d/dA = y^(n-1); d/dx_h = -A (n-1) y^(n-2); d/dn = A y^(n-1) ln y (n continued to
  // the reals).
  Coefficients tension_gradient(double L) const {
    Coefficients d = wlc.tension_gradient(L);
    const double y = L / wlc.lmax - x_h;
    if (y > 0) {
      const double yn2 = std::pow(y, n - 2), yn1 = yn2 * y;
      d[1] -= amplitude * (n - 1) * yn2 * L / (wlc.lmax * wlc.lmax);
      d[2] = yn1;
      d[3] = -amplitude * (n - 1) * yn2;
      d[4] = amplitude * yn1 * std::log(y);
    }
    return d;
  }
  // The added A Lmax y^n/n: d/dLmax = A y^n/n - A y^(n-1) L/Lmax, d/dA = Lmax y^n/n,
  // d/dx_h = -A Lmax y^(n-1), d/dn = A Lmax y^n (ln y / n - 1/n^2).
  Coefficients energy_gradient(double L) const {
    Coefficients d = wlc.energy_gradient(L);
    const double y = L / wlc.lmax - x_h;
    if (y > 0) {
      const double yn1 = std::pow(y, n - 1), yn = yn1 * y;
      d[1] += amplitude * (yn / n - yn1 * L / wlc.lmax);
      d[2] = wlc.lmax * yn / n;
      d[3] = -amplitude * wlc.lmax * yn1;
      d[4] = amplitude * wlc.lmax * yn * (std::log(y) / n - 1.0 / (double(n) * n));
    }
    return d;
  }
  WlcHardening force_scaled(double a) const { return {wlc.force_scaled(a), a * amplitude, x_h, n}; }
  WlcHardening extension_scaled(double s) const {
    return {wlc.extension_scaled(s), amplitude, x_h, n};
  }
};

// A tabulated force-extension curve (core/link_table.hpp), with both axes scaled:
//   f(L) = force_scale f_table(L / extension_scale),  V(L) = force_scale extension_scale
//   V_table(L / extension_scale),  Lmax = extension_scale * (the table's last extension).
struct Tabulated {
  std::shared_ptr<const LinkTable> table;
  double extension_scale = 1.0, inv_extension_scale = 1.0, force_scale = 1.0;
  double eval(double L, double& tension, double* stiffness = nullptr) const {
    double f, df;
    const double V = table->eval(L * inv_extension_scale, f, stiffness ? &df : nullptr);
    tension = force_scale * f;
    if (stiffness) *stiffness = force_scale * df * inv_extension_scale;
    return force_scale * extension_scale * V;
  }
  double max_length() const { return extension_scale * table->max_extension_nm(); }
  Coefficients coefficients() const { return {force_scale, extension_scale}; }
  // With u = L / extension_scale: df/dforce_scale = f_table(u), df/dextension_scale =
  // -force_scale f_table'(u) u / extension_scale.
  Coefficients tension_gradient(double L) const {
    const double u = L * inv_extension_scale;
    double f, df;
    table->eval(u, f, &df);
    return {f, -force_scale * df * u * inv_extension_scale};
  }
  // V = F E V_table(L/E): dV/dF = V/F, dV/dE = (V - f L)/E.
  Coefficients energy_gradient(double L) const {
    double f1;  // per unit force_scale (which may be 0)
    const double V1 = Tabulated{table, extension_scale, inv_extension_scale, 1.0}.eval(L, f1);
    return {V1, force_scale * (V1 - f1 * L) * inv_extension_scale};
  }
  Tabulated force_scaled(double a) const {
    return {table, extension_scale, inv_extension_scale, a * force_scale};
  }
  Tabulated extension_scaled(double s) const {
    return {table, s * extension_scale, 1.0 / (s * extension_scale), force_scale};
  }
};

// One of the laws, chosen at set-up. Outside the hot loop calls go through std::visit; the
// Energy's element loop is instantiated per law instead (core/energy.cpp).
class AnyLinkLaw {
 public:
  using Variant = std::variant<Wlc, Fene, WlcHardening, Tabulated>;  // order of LinkLaw
  AnyLinkLaw() = default;
  template <class Law>
  AnyLinkLaw(Law law) : v_(std::move(law)) {}

  double eval(double L, double& tension, double* stiffness = nullptr) const {
    return std::visit([&](const auto& w) { return w.eval(L, tension, stiffness); }, v_);
  }
  double energy(double L) const {
    double t;
    return eval(L, t);
  }
  double tension(double L) const {
    double t;
    eval(L, t);
    return t;
  }
  double stiffness(double L) const {
    double t, s;
    eval(L, t, &s);
    return s;
  }
  double max_length() const {
    return std::visit([](const auto& w) { return w.max_length(); }, v_);
  }
  Coefficients coefficients() const {
    return std::visit([](const auto& w) { return w.coefficients(); }, v_);
  }
  Coefficients tension_gradient(double L) const {
    return std::visit([&](const auto& w) { return w.tension_gradient(L); }, v_);
  }
  Coefficients energy_gradient(double L) const {
    return std::visit([&](const auto& w) { return w.energy_gradient(L); }, v_);
  }
  AnyLinkLaw force_scaled(double a) const {
    return std::visit([&](const auto& w) { return AnyLinkLaw(w.force_scaled(a)); }, v_);
  }
  AnyLinkLaw extension_scaled(double s) const {
    return std::visit([&](const auto& w) { return AnyLinkLaw(w.extension_scaled(s)); }, v_);
  }
  LinkLaw kind() const { return static_cast<LinkLaw>(v_.index()); }
  const Variant& variant() const { return v_; }

 private:
  Variant v_;
};

}  // namespace erythro::core::kernels

namespace erythro::core {

// The link law of p for a link of reference length L0 = p.L0_nm, unscaled (scale_wlc not
// applied). Throws erythro::Error if the tabulated law has no table.
kernels::AnyLinkLaw make_link_law(const Parameters& p);

// The FENE spring constant used when Parameters::fene_k_pN_per_nm is unset (pN/nm): the k for
// which the FENE network has the same shear modulus as the WLC network with the same p, L0 and
// Lmax, i.e. the same 3 V'(L0)/L0 + V''(L0) (core/moduli.hpp); with q = 1 that also matches
// K, E and nu:
//   k = [3 V'_WLC(L0)/L0 + V''_WLC(L0)] / [3/(1 - x0^2) + (1 + x0^2)/(1 - x0^2)^2],  x0 = L0/Lmax.
double fene_matched_k(const Parameters& p);

}  // namespace erythro::core
