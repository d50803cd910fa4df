#include "core/parameters.hpp"

#include <cmath>
#include <sstream>

#include "mesh/error.hpp"

namespace erythro::core {

Parameters Parameters::deflation() {
  Parameters p;
  p.p_nm = 0.075 * p.L0_nm;
  p.k_bend_kBT = 69.0;
  p.theta0_deg = 0.0;
  return p;
}

Parameters Parameters::coarse_grained(double L0) const {
  Parameters c = *this;
  const double s = L0 / L0_nm;
  c.p_nm = p_nm / s;
  c.L0_nm = L0;
  // Eqs. 2-3 divide by L0^2 and L0^3: the same constraint stiffness per area and per volume.
  c.k_surface = k_surface * s * s;
  c.k_volume = k_volume * s * s * s;
  // The same spontaneous curvature: the angle between neighbouring plaquettes grows with L0.
  c.theta0_deg = theta0_deg * s;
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
}

const char* to_string(BendingModel b) {
  return b == BendingModel::eq4 ? "eq4" : "eq15";
}
const char* to_string(Reference r) {
  return r == Reference::global ? "global" : "per_link";
}

}  // namespace erythro::core
