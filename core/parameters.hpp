#pragma once
// Parameters of the paper's free energy, Eq. 1, named after its symbols.
#include <optional>
#include <string>

namespace erythro::core {

// Eq. 4 (plain hinge sum) or Eq. 15 (hinges weighted by A_alpha A_beta / <A_alpha' A_beta'>).
enum class BendingModel { eq4, eq15 };
// Stress-free reference of the in-plane energy: one global L0 for every link (the paper), or
// each link's own length in a reference geometry (L0_i, Lmax_i = lmax_ratio * L0_i) with C_q
// fixed per plaquette by the same stress-free condition.
enum class Reference { global, per_link };

struct Parameters {
  double L0_nm = 75.0;        // equilibrium spectrin link length L0
  double lmax_ratio = 3.17;   // Lmax / L0 (contour length of the WLC)
  double p_nm = 7.5;          // persistence length p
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

  double lmax_nm() const { return lmax_ratio * L0_nm; }
  // The same membrane on a network of link length L0 (coarse-graining): Lmax/L0 fixed and
  // p L0 fixed keep the shear and area moduli (both scale as kBT/(p L0) at fixed L0/Lmax), and
  // k_bend fixed keeps the bending modulus, which does not depend on L0 (docs/model.md). The
  // constraint prefactors scale as L0^2 (k_surface) and L0^3 (k_volume), the normalizations of
  // Eqs. 2-3, and theta0 as L0, keeping the spontaneous curvature.
  Parameters coarse_grained(double L0) const;
  // Throws erythro::Error naming the first out-of-range parameter.
  void validate() const;
};

const char* to_string(BendingModel b);
const char* to_string(Reference r);

}  // namespace erythro::core
