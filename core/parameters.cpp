#include "core/parameters.hpp"

#include <cmath>
#include <sstream>

#include "base/error.hpp"
#include "core/link_laws.hpp"
#include "core/link_table.hpp"
#include "core/units.hpp"

namespace erythro::core {

Parameters Parameters::deflation() {
  Parameters p;
  p.p_nm = 0.075 * p.L0_nm;
  p.k_bend_kBT = 69.0;
  p.theta0_deg = 0.0;
  return p;
}

namespace {
// The spontaneous angle of plaquettes of side L0_to on the sphere that plaquettes of side
// L0_from at theta0 are inscribed in (Parameters::coarse_grained).
double coarse_grained_theta0_deg(double theta0_deg, double L0_from, double L0_to) {
  if (theta0_deg == 0) return 0;
  const double half = std::abs(theta0_deg) * units::rad_per_deg / 2;
  auto inradius = [](double L) { return L / (2 * std::sqrt(3.0)); };
  // R^2 = rho^2 + (r / tan(theta0 / 2))^2 for the fine network's plaquettes.
  const double R2 = L0_from * L0_from / 3 + std::pow(inradius(L0_from) / std::tan(half), 2);
  const double h2 = R2 - L0_to * L0_to / 3;
  if (!(h2 > 0))
    throw Error("coarse-graining: plaquettes of side " + std::to_string(L0_to) +
                " nm do not fit on the sphere of the spontaneous curvature (radius " +
                std::to_string(std::sqrt(R2)) + " nm) of theta0 = " + std::to_string(theta0_deg) +
                " degrees");
  return std::copysign(2 * std::atan(inradius(L0_to) / std::sqrt(h2)) / units::rad_per_deg,
                       theta0_deg);
}
}  // namespace

Parameters Parameters::coarse_grained(double L0) const {
  Parameters c = *this;
  const double s = L0 / L0_nm;
  c.p_nm = p_nm / s;
  c.L0_nm = L0;
  // Eqs. 2-3 divide by L0^2 and L0^3: the same constraint stiffness per area and per volume.
  c.k_surface = k_surface * s * s;
  c.k_volume = k_volume * s * s * s;
  // The same spontaneous curvature: theta0 is the angle between the normals of two equilateral
  // plaquettes of side L0 inscribed in a sphere of radius R, tan(theta0 / 2) = r / sqrt(R^2 -
  // rho^2) with inradius r = L0 / (2 sqrt 3) and circumradius rho = L0 / sqrt 3 (the normals
  // point through the plaquettes' centres). The coarse network's theta0' is the angle of its
  // plaquettes on the same sphere: about s theta0 (s theta0 itself overstates it by 0.4% at
  // 6.6 degrees).
  c.theta0_deg = coarse_grained_theta0_deg(theta0_deg, L0_nm, L0);
  // The tabulated link law's curve, f(L) -> s f(L/s) (both axes; the other laws follow from p,
  // L0 and lmax_ratio, and FENE's k is kept).
  c.link_table_scale = link_table_scale * s;
  return c;
}

namespace {
void require(bool ok, const char* name, double value, const char* what) {
  if (ok) return;
  std::ostringstream os;
  os << "parameter " << name << " = " << value << " is out of range: " << what;
  throw Error(os.str());
}
}  // namespace

void Parameters::validate() const {
  auto finite = [](double v) { return std::isfinite(v); };
  require(finite(L0_nm) && L0_nm > 0, "L0", L0_nm, "must be a positive length in nm");
  require(finite(lmax_ratio) && lmax_ratio > 1, "lmax_ratio", lmax_ratio,
          "Lmax/L0 must exceed 1 (the WLC diverges at Lmax)");
  require(finite(p_nm) && p_nm > 0, "p", p_nm, "persistence length must be positive (nm)");
  require(finite(q) && q > 0, "q", q, "plaquette exponent must be positive");
  require(finite(k_bend_kBT) && k_bend_kBT >= 0, "k_bend", k_bend_kBT, "must be >= 0 (kBT)");
  require(finite(theta0_deg) && std::abs(theta0_deg) < 90, "theta0", theta0_deg,
          "spontaneous angle must be within (-90, 90) degrees");
  require(finite(k_surface) && k_surface >= 0, "k_surface", k_surface, "must be >= 0");
  require(finite(k_volume) && k_volume >= 0, "k_volume", k_volume, "must be >= 0");
  if (area_desired_nm2)
    require(finite(*area_desired_nm2) && *area_desired_nm2 > 0, "area", *area_desired_nm2,
            "desired area must be positive (nm^2)");
  if (volume_desired_nm3)
    require(finite(*volume_desired_nm3) && *volume_desired_nm3 > 0, "volume", *volume_desired_nm3,
            "desired volume must be positive (nm^3)");
  const std::pair<const char*, double> scales[] = {{"scale_wlc", scale_wlc},
                                                   {"scale_plaquette", scale_plaquette},
                                                   {"scale_bending", scale_bending},
                                                   {"scale_surface", scale_surface},
                                                   {"scale_volume", scale_volume}};
  for (const auto& [name, s] : scales) require(finite(s) && s >= 0, name, s, "must be >= 0");

  // Link-law parameters (checked whichever law is chosen: a bad value is an error even where
  // it is not used).
  if (fene_k_pN_per_nm)
    require(finite(*fene_k_pN_per_nm) && *fene_k_pN_per_nm > 0, "fene_k", *fene_k_pN_per_nm,
            "the FENE spring constant must be positive (pN/nm)");
  require(finite(hardening_onset_ratio) && hardening_onset_ratio > 0 &&
              hardening_onset_ratio < lmax_ratio,
          "hardening_onset", hardening_onset_ratio,
          "L_h/L0 must lie in (0, lmax_ratio): the hardening must start below Lmax");
  require(finite(hardening_beta) && hardening_beta >= 0, "hardening_beta", hardening_beta,
          "the hardening amplitude must be >= 0 (in units of kBT/p)");
  require(hardening_exponent >= 3 && hardening_exponent <= 12, "hardening_exponent",
          hardening_exponent,
          "must be an integer from 3 (the least for which V is C2 at L_h) to 12");
  require(finite(link_table_scale) && link_table_scale > 0, "link_table_scale", link_table_scale,
          "the table's axis scale must be positive");
  if (link_law == LinkLaw::tabulated) {
    if (!link_table)
      throw Error(
          "parameter link_table is not set: the tabulated link law needs a force-extension "
          "table (core::read_link_table_csv)");
    const double lmax = link_table_scale * link_table->max_extension_nm();
    if (!(L0_nm < lmax)) {
      std::ostringstream os;
      os << "parameter L0 = " << L0_nm << " is out of range: it must be shorter than the largest "
         << "extension of the link table " << link_table->source() << " (" << lmax
         << " nm, scaled by link_table_scale = " << link_table_scale << ")";
      throw Error(os.str());
    }
    // The stress-free C_q (Eq. 7; core/energy.hpp) balances the links' tension at L0 by the
    // plaquettes' pressure, which needs a positive tension.
    const double f0 = make_link_law(*this).tension(L0_nm);
    if (!(f0 > 0)) {
      std::ostringstream os;
      os << "parameter link_table (" << link_table->source() << ") is out of range: its force at "
         << "L0 = " << L0_nm << " nm is " << f0 << " pN; the stress-free reference (Eq. 7) needs "
         << "a link in tension at L0";
      throw Error(os.str());
    }
  }
}

const char* to_string(BendingModel b) {
  return b == BendingModel::eq4 ? "eq4" : "eq15";
}
const char* to_string(Reference r) {
  return r == Reference::global ? "global" : "per_link";
}
const char* to_string(LinkLaw l) {
  static const char* names[] = {"wlc", "fene", "wlc_hardening", "tabulated"};
  return names[static_cast<int>(l)];
}
std::optional<LinkLaw> link_law_from_string(std::string_view name) {
  for (LinkLaw l : {LinkLaw::wlc, LinkLaw::fene, LinkLaw::wlc_hardening, LinkLaw::tabulated})
    if (name == to_string(l)) return l;
  return std::nullopt;
}

}  // namespace erythro::core
