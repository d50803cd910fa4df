#pragma once
// Homogenized moduli of the network energy (docs/model.md derives the closed forms).
//
// "Measured" values come from the code's own element kernels: the in-plane energy density
// W(F) of a flat periodic equilateral patch (link length L0) under homogeneous deformations F,
// and the hinge energy of a flat lattice laid on a quadratic height field z = x^T c x / 2.
// Second derivatives are central differences with Richardson extrapolation (error O(h^4) for a
// smooth law; O(h), h = 1e-3 the strain step, where V''' jumps at L0: a tabulated law with a
// knot at L0, or wlc_hardening with n = 3 and L_h = L0).
//
// Closed forms, for V the link law at L0 (the WLC of Eq. 9 by default, or any of
// core/link_laws.hpp) and q the plaquette exponent:
//   mu = sqrt(3)/4 (3 V'/L0 + V''),   K = sqrt(3)/2 ((2q+1) V'/L0 + V''),
//   E = 4 K mu / (K + mu),   nu = (K - mu) / (K + mu),
//   kappa_c = sqrt(3)/2 k,   kappa_g = -2/sqrt(3) k,
//   kappa = kappa_c + kappa_g/2 = k / (2 sqrt(3))  (the paper's k_bend = 2 sqrt(3) kappa),
// with k = k_bend cos(theta0), the curvature of k_bend [1 - cos(theta - theta0)] at theta = 0
// (theta0 = 1 degree changes kappa by 1.5e-4 relative to the paper's k_bend / (2 sqrt(3))).
#include <Eigen/Core>

#include "core/parameters.hpp"

namespace erythro::core {

struct ModulusPair {
  double measured, closed_form;
};

struct Moduli {
  ModulusPair mu_uN_per_m;  // shear modulus
  ModulusPair K_uN_per_m;   // area dilation modulus
  ModulusPair E_uN_per_m;   // Young's modulus in uniaxial tension
  ModulusPair nu;           // Poisson ratio
  ModulusPair kappa_J;      // average bending modulus kappa_c + kappa_g/2
  ModulusPair kappa_c_J;    // curvature (Helfrich) modulus
  ModulusPair kappa_g_J;    // Gaussian modulus
};

// Throws erythro::Error if the in-plane terms are scaled differently (the patch is then not
// stress-free and its moduli are not defined by these formulas).
Moduli homogenized_moduli(const Parameters& p);

// In-plane energy per reference area (pN/nm) of the periodic equilateral patch under the
// homogeneous in-plane deformation F (links, plaquettes; scaled as in p).
double patch_energy_density(const Parameters& p, const Eigen::Matrix2d& F);

// Bending energy per area (pN/nm) of the equilateral lattice (link L0) laid on the height field
// z = x^T c x / 2, summed over one hinge of each of the three link directions.
double hinge_energy_density(const Parameters& p, const Eigen::Matrix2d& curvature);

}  // namespace erythro::core
