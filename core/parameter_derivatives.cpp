#include "core/parameter_derivatives.hpp"

#include <cmath>

#include "base/error.hpp"
#include "core/units.hpp"

namespace erythro::core {

namespace {
struct Entry {
  ModelParameter which;
  const char* name;
  const char* unit;
  double Parameters::*member;
};
constexpr Entry kEntries[] = {
    {ModelParameter::p, "p", "nm", &Parameters::p_nm},
    {ModelParameter::k_bend, "k_bend", "kBT", &Parameters::k_bend_kBT},
    {ModelParameter::theta0, "theta0", "deg", &Parameters::theta0_deg},
    {ModelParameter::k_surface, "k_surface", "", &Parameters::k_surface},
    {ModelParameter::k_volume, "k_volume", "", &Parameters::k_volume},
    {ModelParameter::lmax_ratio, "lmax_ratio", "", &Parameters::lmax_ratio},
};
const Entry& entry(ModelParameter m) {
  return kEntries[static_cast<int>(m)];
}

// The gradient at x of the terms `keep` leaves on, with the energy's parameters changed by
// `change` and its desired area and volume kept: the terms' own kernels, through an Energy.
template <class Change>
mesh::Points terms_gradient(const Energy& energy, const mesh::Points& reference,
                            const mesh::Points& x, std::initializer_list<Term> keep,
                            Change&& change) {
  Parameters q = energy.parameters();
  auto on = [&](Term t) {
    for (Term k : keep)
      if (k == t) return true;
    return false;
  };
  if (!on(Term::wlc)) q.scale_wlc = 0;
  if (!on(Term::plaquette)) q.scale_plaquette = 0;
  if (!on(Term::bending)) q.scale_bending = 0;
  if (!on(Term::surface)) q.scale_surface = 0;
  if (!on(Term::volume)) q.scale_volume = 0;
  q.area_desired_nm2 = energy.area_desired();
  q.volume_desired_nm3 = energy.volume_desired();
  change(q);
  const Energy part(energy.topology(), q, reference);
  mesh::Points g;
  if (!part.evaluate(x, &g).feasible)
    throw Error("parameter derivative: the state is outside the energy's domain: " +
                describe_infeasibility(part, x));
  return g;
}
constexpr auto unchanged = [](Parameters&) {};

// lmax_ratio of the WLC: the link kernel -V''(L) L / ratio along each link, plus the
// plaquettes' C_q, proportional to V'(L0) at x0 = L0/Lmax = 1/ratio for every plaquette.
mesh::Points lmax_ratio_gradient(const Energy& energy, const mesh::Points& reference,
                                 const mesh::Points& x) {
  const Parameters& p = energy.parameters();
  if (p.link_law != LinkLaw::wlc)
    throw Error(std::string("parameter derivative: lmax_ratio is implemented for the WLC link "
                            "law (Eq. 9), not for ") +
                to_string(p.link_law));
  const double ratio = p.lmax_ratio;
  const kernels::Wlc w{units::kBT / p.p_nm, p.lmax_nm()};
  const double dlnC = -w.stiffness(p.L0_nm) * p.L0_nm / (ratio * w.tension(p.L0_nm));
  mesh::Points g = dlnC * terms_gradient(energy, reference, x, {Term::plaquette}, unchanged);
  if (!energy.active(Term::wlc)) return g;
  const auto& links = energy.topology().links();
  for (int i = 0; i < static_cast<int>(links.size()); ++i) {
    const Eigen::Vector3d d = x.col(links[i][0]) - x.col(links[i][1]);
    const double L = d.norm();
    double tension, stiffness;
    energy.link_derivatives(i, L, tension, stiffness);
    // The link's gradient at xa is V'(L) d / L, and dV'/d ratio = -V''(L) L / ratio.
    const Eigen::Vector3d gi = (-stiffness / ratio) * d;
    g.col(links[i][0]) += gi;
    g.col(links[i][1]) -= gi;
  }
  return g;
}
}  // namespace

const char* to_string(ModelParameter m) {
  return entry(m).name;
}
const char* unit_of(ModelParameter m) {
  return entry(m).unit;
}
double& value_of(Parameters& p, ModelParameter m) {
  return p.*(entry(m).member);
}
std::optional<ModelParameter> model_parameter_from_string(const std::string& name) {
  for (const Entry& e : kEntries)
    if (name == e.name) return e.which;
  return std::nullopt;
}
std::vector<std::string> model_parameter_names() {
  std::vector<std::string> names;
  for (const Entry& e : kEntries) names.push_back(e.name);
  return names;
}

mesh::Points parameter_gradient(const Energy& energy, const mesh::Points& reference,
                                const mesh::Points& x, ModelParameter which) {
  const Parameters& p = energy.parameters();
  switch (which) {
    case ModelParameter::p: {
      // A law without a persistence length (a FENE spring with its k given, a table) does not
      // depend on p; a FENE spring matched to the WLC (k unset) is proportional to 1/p.
      const bool depends = p.link_law == LinkLaw::wlc || p.link_law == LinkLaw::wlc_hardening ||
                           (p.link_law == LinkLaw::fene && !p.fene_k_pN_per_nm);
      const mesh::Points g =
          terms_gradient(energy, reference, x, {Term::wlc, Term::plaquette}, unchanged);
      return depends ? mesh::Points(-g / p.p_nm) : mesh::Points(mesh::Points::Zero(3, x.cols()));
    }
    case ModelParameter::k_bend:
      return terms_gradient(energy, reference, x, {Term::bending},
                            [](Parameters& q) { q.k_bend_kBT = 1; });
    case ModelParameter::k_surface:
      return terms_gradient(energy, reference, x, {Term::surface},
                            [](Parameters& q) { q.k_surface = 1; });
    case ModelParameter::k_volume:
      return terms_gradient(energy, reference, x, {Term::volume},
                            [](Parameters& q) { q.k_volume = 1; });
    case ModelParameter::theta0: {
      const mesh::Points Gc = terms_gradient(energy, reference, x, {Term::bending},
                                             [](Parameters& q) { q.theta0_deg = 0; });
      const mesh::Points G45 = terms_gradient(energy, reference, x, {Term::bending},
                                              [](Parameters& q) { q.theta0_deg = 45; });
      const mesh::Points Gs = std::sqrt(2.0) * G45 - Gc;
      const double t0 = p.theta0_deg * units::rad_per_deg;
      return units::rad_per_deg * (-std::sin(t0) * Gc + std::cos(t0) * Gs);
    }
    case ModelParameter::lmax_ratio:
      return lmax_ratio_gradient(energy, reference, x);
  }
  throw Error("parameter derivative: unknown parameter");
}

}  // namespace erythro::core
