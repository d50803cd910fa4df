#include "core/link_laws.hpp"

#include "base/error.hpp"
#include "core/units.hpp"

namespace erythro::core {

double fene_matched_k(const Parameters& p) {
  // Both networks' shear moduli are sqrt(3)/4 (3 V'(L0)/L0 + V''(L0)) (core/moduli.hpp); the
  // FENE's V'(L0)/L0 = k/(1 - x0^2) and V''(L0) = k (1 + x0^2)/(1 - x0^2)^2 are linear in k.
  const kernels::Wlc w{units::kBT / p.p_nm, p.lmax_nm()};
  const double L0 = p.L0_nm, x2 = 1.0 / (p.lmax_ratio * p.lmax_ratio), r = 1.0 / (1.0 - x2);
  double t, s;
  w.eval(L0, t, &s);
  return (3.0 * t / L0 + s) / (3.0 * r + (1.0 + x2) * r * r);
}

kernels::AnyLinkLaw make_link_law(const Parameters& p) {
  const kernels::Wlc wlc{units::kBT / p.p_nm, p.lmax_nm()};
  switch (p.link_law) {
    case LinkLaw::wlc:
      return wlc;
    case LinkLaw::fene:
      return kernels::Fene{p.fene_k_pN_per_nm ? *p.fene_k_pN_per_nm : fene_matched_k(p),
                           p.lmax_nm()};
    case LinkLaw::wlc_hardening:
      return kernels::WlcHardening{wlc, wlc.kBT_over_p * p.hardening_beta,
                                   p.hardening_onset_ratio / p.lmax_ratio, p.hardening_exponent};
    case LinkLaw::tabulated:
      if (!p.link_table)
        throw Error("parameter link_table is not set: the tabulated link law needs a table");
      // Both axes scaled by s = link_table_scale: f(L) = s f_table(L / s).
      return kernels::Tabulated{p.link_table, p.link_table_scale, 1.0 / p.link_table_scale,
                                p.link_table_scale};
  }
  throw Error("unknown link law");
}

}  // namespace erythro::core
