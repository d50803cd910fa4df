#pragma once
// Parameter derivatives of Eq. 1 at fixed junction positions: each term's dE/d theta and the
// mixed derivatives d(dF/dx)/d theta, the right-hand side of the implicit-function theorem (IFT) at
// an equilibrium g(x, theta) = 0, H dx/dtheta = -dg/dtheta (minimizers/sensitivity.hpp;
// docs/model.md, "Sensitivities").
//
// Every parameter enters a term in one of four ways, and each has one exact form built from the
// terms' own kernels (core/kernels.hpp, core/link_laws.hpp), so no formula of the paper is
// written twice:
//   a scalar prefactor   the bending term is proportional to scale_bending k_bend (Eqs. 4, 15),
//                        the constraints to scale k / L0^2 and scale k / L0^3 (Eqs. 3, 2), the
//                        plaquettes to scale_plaquette C_q (Eq. 7), with C_q proportional to
//                        V'(L0) L0^(1+2q) (global reference) or V'(L0) (per link):
//                        dg_T/dtheta = d(prefactor)/dtheta times the term's gradient per unit
//                        prefactor;
//   the link law         V'(L) depends on the law's coefficients c (kBT/p and Lmax of the WLC,
//                        k of FENE, the hardening's amplitude, onset and exponent, a table's
//                        scales), which make_link_law sets from the parameters:
//                        dV'/dtheta = (dV'/dc)(L) . dc/dtheta, dV'/dc the law's own
//                        tension_gradient; the same at L0 for C_q's V'(L0);
//   theta0               k [1 - cos(theta - theta0)] is linear in (cos theta0, sin theta0), for
//                        Eq. 4 and Eq. 15: the term is K - cos theta0 C - sin theta0 S, from
//                        the term at three theta0;
//   q                    C_alpha / A^q with C_alpha proportional to A0_alpha^q / q gives
//                        dE_alpha/dq = E_alpha (ln(A0_alpha / A_alpha) - 1/q) and
//                        dg_alpha/dq = ln(A0_alpha / A_alpha) g_alpha per plaquette.
// The energies' derivatives take the same forms, with the laws' energy_gradient.
// The maps from the parameters to the prefactors and to c are a few lines of algebra
// (make_link_law, fene_matched_k); their derivatives dc/dtheta are taken by central differences
// of those same functions (relative error about 1e-10), so that the maps have one home. The
// hardening exponent is an integer: it is continued to the reals through y^(n-1), and dn/dn = 1.
// The dead loads' derivative with respect to their total force is the study's (minus the unit
// loads): they are not a parameter of the Energy.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/energy.hpp"

namespace erythro::core {

enum class ModelParameter {
  p,
  L0,
  lmax_ratio,
  q,
  k_bend,
  theta0,
  k_surface,
  k_volume,
  scale_inplane,  // scale_wlc and scale_plaquette together
  scale_bending,
  fene_k,
  hardening_onset,
  hardening_beta,
  hardening_exponent,
  link_table_scale,
};

// The parameter's name as the parameter keys spell it ("p", "k_bend", "theta0", ...) and its
// unit ("nm", "kBT", "deg", "pN/nm", "").
const char* to_string(ModelParameter m);
const char* unit_of(ModelParameter m);
// Its value in p (fene_k unset: the matched k; scale_inplane: scale_wlc), and p with it set to
// v (scale_inplane sets both scales). Throws erythro::Error for a hardening_exponent that is
// not an integer, naming it.
double value_of(const Parameters& p, ModelParameter m);
void set_value(Parameters& p, ModelParameter m, double v);
// True for the parameters that take integer values only (the hardening exponent).
bool is_integer(ModelParameter m);
std::optional<ModelParameter> model_parameter_from_string(const std::string& name);
// Every name model_parameter_from_string accepts.
std::vector<std::string> model_parameter_names();

// d(dF/dx)/d theta at x (3 x N, pN per unit of theta in unit_of()) for the energy `energy`
// built on `reference` (its per-link lengths, if any). A parameter the energy does not depend
// on (p with a FENE k given, the hardening's with another law) gives zeros. Throws
// erythro::Error where x is outside the energy's domain, or for scale_inplane when scale_wlc
// and scale_plaquette differ.
mesh::Points parameter_gradient(const Energy& energy, const mesh::Points& reference,
                                const mesh::Points& x, ModelParameter which);

// The same with each term's dE/d theta at fixed x (pN nm per unit; the loads' term 0): the
// parameter's explicit part of d E_term/d theta, to which an equilibrium's observables add
// g_term . dx/d theta.
struct ParameterDerivative {
  EnergyTerms energy;
  mesh::Points gradient;
};
ParameterDerivative parameter_derivative(const Energy& energy, const mesh::Points& reference,
                                         const mesh::Points& x, ModelParameter which);

// Each term's gradient at x (the loads': minus their forces), from one Energy per term: with
// dx/d theta, d E_term/d theta = its explicit part + g_term . dx/d theta.
std::array<mesh::Points, kNumTerms> term_gradients(const Energy& energy,
                                                   const mesh::Points& reference,
                                                   const mesh::Points& x);

}  // namespace erythro::core
