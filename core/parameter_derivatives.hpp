#pragma once
// Mixed derivatives d(dF/dx)/d theta of Eq. 1 with respect to its parameters theta, at fixed
// junction positions: the right-hand side of the implicit-function theorem (IFT) at an
// equilibrium g(x, theta) = 0, H dx/dtheta = -dg/dtheta (minimizers/sensitivity.hpp;
// docs/model.md, "Sensitivities").
//
// Each parameter enters its terms in a form that makes the derivative exact from the terms'
// own gradients (the element kernels of core/kernels.hpp, through the Energy), so no formula
// of the paper is written twice:
//   p          every link law with a persistence length (WLC, Eq. 9; the hardening law) is
//              V = (kBT/p) v(L), and C_q of Eq. 7 is proportional to V'(L0): the link and
//              plaquette terms are both proportional to 1/p, dg/dp = -(g_links + g_plaquettes)/p;
//   k_bend     Eqs. 4 and 15 are linear in k_bend: dg/dk_bend is the bending gradient at 1 kBT;
//   k_surface, k_volume   likewise Eqs. 3 and 2;
//   theta0     k [1 - cos(theta - theta0)] = k [1 - cos theta0 cos theta - sin theta0 sin theta]
//              is linear in (cos theta0, sin theta0), for Eq. 4 and for Eq. 15's normalized sum,
//              so g_bend(theta0) = cos theta0 G_c + sin theta0 G_s with G_c = g_bend(0) and
//              G_s from g_bend(45 deg); dg/dtheta0 = -sin theta0 G_c + cos theta0 G_s;
//   lmax_ratio (the WLC) the link kernel dV'/d(Lmax/L0) = -V''(L) L / (Lmax/L0) for every link
//              (Lmax_i = ratio L0_i with a per-link reference, ratio L0 without), and C_q's
//              relative change d ln V'(L0) / d ratio, the same for every plaquette, times the
//              plaquette gradient.
// The dead loads' derivative with respect to their total force is the study's
// (minus the unit loads): they are not a parameter of the Energy.
#include <optional>
#include <string>
#include <vector>

#include "core/energy.hpp"

namespace erythro::core {

enum class ModelParameter { p, k_bend, theta0, k_surface, k_volume, lmax_ratio };

// The parameter's name as the flags spell it ("p", "k_bend", "theta0", ...), its unit ("nm",
// "kBT", "deg", ""), and the parameters' member it is.
const char* to_string(ModelParameter m);
const char* unit_of(ModelParameter m);
double& value_of(Parameters& p, ModelParameter m);
std::optional<ModelParameter> model_parameter_from_string(const std::string& name);
// Every name model_parameter_from_string accepts.
std::vector<std::string> model_parameter_names();

// d(dF/dx)/d theta at x (3 x N, pN per unit of theta in unit_of()) for the energy `energy`
// built on `reference` (its per-link lengths, if any). Throws erythro::Error where the
// parameter does not enter the energy as above (p or lmax_ratio with a law that has no
// persistence length or contour length; lmax_ratio with a law other than the WLC), naming it.
mesh::Points parameter_gradient(const Energy& energy, const mesh::Points& reference,
                                const mesh::Points& x, ModelParameter which);

}  // namespace erythro::core
