#pragma once
// Parameters of the paper's free energy, Eq. 1, named after its symbols.
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace erythro::core {

// Eq. 4 (plain hinge sum) or Eq. 15 (hinges weighted by A_alpha A_beta / <A_alpha' A_beta'>).
enum class BendingModel { eq4, eq15 };
// Stress-free reference of the in-plane energy: one global L0 for every link (the paper), or
// each link's own length in a reference geometry (L0_i, Lmax_i = lmax_ratio * L0_i) with C_q
// fixed per plaquette by the same stress-free condition.
enum class Reference { global, per_link };
// Force-extension law of a spectrin link (core/link_laws.hpp): the paper's worm-like chain
// (Eqs. 8-9), a FENE spring, the WLC with an enthalpic hardening term, or a tabulated curve.
enum class LinkLaw { wlc, fene, wlc_hardening, tabulated };

class LinkTable;  // core/link_table.hpp

struct Parameters {
  double L0_nm = 75.0;        // equilibrium spectrin link length L0
  double lmax_ratio = 3.17;   // Lmax / L0 (contour length of the WLC, FENE and hardening laws)
  double p_nm = 7.5;          // persistence length p (WLC and hardening laws; FENE's matched k)
  double q = 1.0;             // exponent of the plaquette term C_q / A^q (Eq. 7)
  double k_bend_kBT = 200.0;  // k_bend of Eq. 4, in kB T
  double theta0_deg = 1.0;    // spontaneous angle between adjacent plaquettes
  double k_surface = 600.0;   // Eq. 3 prefactor (dimensionless)
  double k_volume = 600.0;    // Eq. 2 prefactor (dimensionless)
  // Desired total area and volume of Eqs. 2-3; unset means the reference geometry's own.
  std::optional<double> area_desired_nm2;
  std::optional<double> volume_desired_nm3;
  BendingModel bending = BendingModel::eq4;
  Reference reference = Reference::global;

  // Link law (core/link_laws.hpp gives the formulas). Every law is evaluated at a link's
  // reference length L0 for the stress-free C_q and the moduli, and is +infinity beyond its
  // maximum length (Lmax = lmax_ratio L0, or the table's last extension).
  LinkLaw link_law = LinkLaw::wlc;
  // fene: V = -(k/2) Lmax^2 ln(1 - (L/Lmax)^2). Spring constant k in pN/nm; unset means
  // fene_matched_k(): the WLC network's shear modulus with the same p, L0, Lmax (0.004091 pN/nm
  // for the paper's p = 7.5 nm, L0 = 75 nm, Lmax = 3.17 L0).
  std::optional<double> fene_k_pN_per_nm;
  // wlc_hardening: V = V_WLC + (kBT/p) beta Lmax y^n / n, y = max(0, (L - L_h)/Lmax).
  // Onset L_h / L0 (dimensionless, in (0, lmax_ratio)); 1 keeps C_q and the small-strain moduli
  // those of the WLC and stiffens every stretch beyond the rest length.
  double hardening_onset_ratio = 1.0;
  // beta, dimensionless (force in units of kBT/p). With n = 4 and L_h = L0, 87 makes a link's
  // tangent stiffness at 50% strain that of the pure WLC at 100% strain (to 0.3%): hardening at
  // half the strain (Li et al. 2005, discussion of Fig. 8). Illustrative, not fitted to data.
  double hardening_beta = 87.0;
  // n, integer in [3, 12]. n >= 3 makes V twice continuously differentiable at L_h; the default
  // 4 also makes the stiffness V'' smooth there (C3), which matters at L_h = L0 where a relaxed
  // network's links sit.
  int hardening_exponent = 4;
  // tabulated: force-extension curve (read_link_table_csv in core/link_table.hpp), used as
  // f(L) = s f_table(L / s), V(L) = s^2 V_table(L / s) with s = link_table_scale
  // (dimensionless; both axes scaled, which keeps V'(L0)/L0 and V''(L0) and hence the moduli
  // when coarse_grained() scales L0 by s).
  std::shared_ptr<const LinkTable> link_table;
  double link_table_scale = 1.0;
  // Scale of each term; 0 switches the term off, and a term that is off is not evaluated.
  double scale_wlc = 1.0;
  double scale_plaquette = 1.0;
  double scale_bending = 1.0;
  double scale_surface = 1.0;
  double scale_volume = 1.0;

  // Optical-tweezers set of the paper (Figs. 4, 6-8): p = 0.1 L0, k_bend = 200 kBT, theta0 = 1.
  static Parameters tweezers() { return {}; }
  // Volume-deflation set (Fig. 5): p = 0.075 L0, k_bend = 69 kBT, theta0 = 0.
  static Parameters deflation();

  // Lmax of the WLC, FENE and hardening laws (the tabulated law's is its table's).
  double lmax_nm() const { return lmax_ratio * L0_nm; }
  // The same membrane on a network of link length L0 (coarse-graining by c = L0 / L0_nm):
  // Lmax/L0 fixed and p L0 fixed keep the shear and area moduli (both scale as kBT/(p L0) at
  // fixed L0/Lmax), and k_bend fixed keeps the bending modulus, which does not depend on L0
  // (docs/model.md). The constraint prefactors scale as L0^2 (k_surface) and L0^3 (k_volume),
  // the normalizations of Eqs. 2-3, and theta0 as L0, keeping the spontaneous curvature.
  // For every link law the force-extension curve becomes f_c(L) = c f(L/c):
  // extension and force axes both scaled by c, so V'(L0)/L0 and V''(L0), and with them every
  // in-plane modulus, stay the same. That is p -> p/c for the WLC and the hardening law (beta,
  // L_h/L0 and n unchanged), k unchanged for FENE (an unset k is re-matched and comes out the
  // same), and link_table_scale -> c link_table_scale for the table.
  Parameters coarse_grained(double L0) const;
  // Throws erythro::Error naming the first out-of-range parameter.
  void validate() const;
};

const char* to_string(BendingModel b);
const char* to_string(Reference r);
const char* to_string(LinkLaw l);
// "wlc", "fene", "wlc_hardening", "tabulated"; nullopt for anything else.
std::optional<LinkLaw> link_law_from_string(std::string_view name);

}  // namespace erythro::core
