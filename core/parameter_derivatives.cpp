#include "core/parameter_derivatives.hpp"

#include <cmath>

#include "base/error.hpp"
#include "core/units.hpp"

namespace erythro::core {

namespace {
template <double Parameters::*M>
double get(const Parameters& p) {
  return p.*M;
}
template <double Parameters::*M>
void set(Parameters& p, double v) {
  p.*M = v;
}

struct Entry {
  ModelParameter which;
  const char* name;
  const char* unit;
  double (*get)(const Parameters&);
  void (*set)(Parameters&, double);
};
const Entry kEntries[] = {
    {ModelParameter::p, "p", "nm", get<&Parameters::p_nm>, set<&Parameters::p_nm>},
    {ModelParameter::L0, "L0", "nm", get<&Parameters::L0_nm>, set<&Parameters::L0_nm>},
    {ModelParameter::lmax_ratio, "lmax_ratio", "", get<&Parameters::lmax_ratio>,
     set<&Parameters::lmax_ratio>},
    {ModelParameter::q, "q", "", get<&Parameters::q>, set<&Parameters::q>},
    {ModelParameter::k_bend, "k_bend", "kBT", get<&Parameters::k_bend_kBT>,
     set<&Parameters::k_bend_kBT>},
    {ModelParameter::theta0, "theta0", "deg", get<&Parameters::theta0_deg>,
     set<&Parameters::theta0_deg>},
    {ModelParameter::k_surface, "k_surface", "", get<&Parameters::k_surface>,
     set<&Parameters::k_surface>},
    {ModelParameter::k_volume, "k_volume", "", get<&Parameters::k_volume>,
     set<&Parameters::k_volume>},
    {ModelParameter::scale_inplane, "scale_inplane", "", get<&Parameters::scale_wlc>,
     [](Parameters& p, double v) { p.scale_wlc = p.scale_plaquette = v; }},
    {ModelParameter::scale_bending, "scale_bending", "", get<&Parameters::scale_bending>,
     set<&Parameters::scale_bending>},
    {ModelParameter::fene_k, "fene_k", "pN/nm",
     [](const Parameters& p) {
       return p.fene_k_pN_per_nm ? *p.fene_k_pN_per_nm : fene_matched_k(p);
     },
     [](Parameters& p, double v) { p.fene_k_pN_per_nm = v; }},
    {ModelParameter::hardening_onset, "hardening_onset", "",
     get<&Parameters::hardening_onset_ratio>, set<&Parameters::hardening_onset_ratio>},
    {ModelParameter::hardening_beta, "hardening_beta", "", get<&Parameters::hardening_beta>,
     set<&Parameters::hardening_beta>},
    {ModelParameter::hardening_exponent, "hardening_exponent", "",
     [](const Parameters& p) { return static_cast<double>(p.hardening_exponent); },
     [](Parameters& p, double v) {
       if (v != std::round(v))
         throw Error("parameter hardening_exponent = " + std::to_string(v) + " is not an integer");
       p.hardening_exponent = static_cast<int>(v);
     }},
    {ModelParameter::link_table_scale, "link_table_scale", "", get<&Parameters::link_table_scale>,
     set<&Parameters::link_table_scale>},
};
const Entry& entry(ModelParameter m) {
  return kEntries[static_cast<int>(m)];
}

// What the terms take from the parameters besides the positions, as the Energy builds them
// (core/energy.cpp): the prefactors of the bending term and the constraints, the plaquettes'
// scale, L0 (C_q's V'(L0) L0^(1+2q)), and the law's coefficients (make_link_law; unscaled, as
// in C_q).
struct Dependence {
  double L0 = 0, scale_wlc = 0, scale_plaquette = 0, bending = 0, surface = 0, volume = 0;
  kernels::Coefficients law{};
};
Dependence dependence(const Parameters& p) {
  const double L0 = p.L0_nm;
  return {L0,
          p.scale_wlc,
          p.scale_plaquette,
          p.scale_bending * p.k_bend_kBT,
          p.scale_surface * p.k_surface / (L0 * L0),
          p.scale_volume * p.k_volume / (L0 * L0 * L0),
          make_link_law(p).coefficients()};
}

// The step of the central differences in theta: the maps are smooth algebra, so the truncation
// (h/theta)^2 and the rounding 1e-16 theta/h are both about 1e-10.
double step_of(double v) {
  return 1e-5 * std::max(std::abs(v), 1.0);
}

// d dependence() / d theta at p. The integer exponent enters only as the hardening's n.
Dependence rate(const Parameters& p, ModelParameter m) {
  Dependence d;
  if (is_integer(m)) {
    d.law[4] = 1;
    return d;
  }
  const double v = value_of(p, m), h = step_of(v);
  Parameters a = p, b = p;
  set_value(a, m, v + h);
  set_value(b, m, v - h);
  const Dependence A = dependence(a), B = dependence(b);
  auto diff = [h](double x, double y) { return (x - y) / (2 * h); };
  d = {diff(A.L0, B.L0),
       diff(A.scale_wlc, B.scale_wlc),
       diff(A.scale_plaquette, B.scale_plaquette),
       diff(A.bending, B.bending),
       diff(A.surface, B.surface),
       diff(A.volume, B.volume)};
  for (size_t k = 0; k < d.law.size(); ++k) d.law[k] = diff(A.law[k], B.law[k]);
  return d;
}

double dot(const kernels::Coefficients& a, const kernels::Coefficients& b) {
  double s = 0;
  for (size_t k = 0; k < a.size(); ++k) s += a[k] * b[k];
  return s;
}

// d E_t/d theta and d g_t/d theta of one part of the derivative.
struct Part {
  double value = 0;
  mesh::Points g;
};
Part zero_part(const mesh::Points& x) {
  return {0, mesh::Points::Zero(3, x.cols())};
}
Part operator*(double a, Part p) {
  p.value *= a;
  p.g *= a;
  return p;
}

// The value and gradient at x of the one term `t`, with the energy's parameters changed by
// `change` and its desired area and volume kept: the term's own kernels, through an Energy.
template <class Change>
Part term_at(const Energy& energy, const mesh::Points& reference, const mesh::Points& x, Term t,
             Change&& change) {
  Parameters q = energy.parameters();
  q.scale_wlc = t == Term::wlc ? q.scale_wlc : 0;
  q.scale_plaquette = t == Term::plaquette ? q.scale_plaquette : 0;
  q.scale_bending = t == Term::bending ? q.scale_bending : 0;
  q.scale_surface = t == Term::surface ? q.scale_surface : 0;
  q.scale_volume = t == Term::volume ? q.scale_volume : 0;
  q.area_desired_nm2 = energy.area_desired();
  q.volume_desired_nm3 = energy.volume_desired();
  change(q);
  const Energy part(energy.topology(), q, reference);
  Part out;
  const EnergyTerms e = part.evaluate(x, &out.g);
  if (!e.feasible)
    throw Error("parameter derivative: the state is outside the energy's domain: " +
                describe_infeasibility(part, x));
  out.value = e[t];
  return out;
}

// The links: dV_i/dtheta = (dV/dc)(L_i) . dc_i/dtheta and dV'_i/dtheta = (dV'/dc)(L_i) .
// dc_i/dtheta along each link, c_i the coefficients of link i's law (scale_wlc applied; with
// per-link references, the law stretched by L0_i / L0 as the Energy does).
Part link_part(const Energy& energy, const mesh::Points& reference, const mesh::Points& x,
               ModelParameter m, const Dependence& d) {
  const Parameters& p = energy.parameters();
  Part out = zero_part(x);
  bool moves = d.L0 != 0 || d.scale_wlc != 0;
  for (double c : d.law) moves = moves || c != 0;
  if (!moves) return out;
  const bool per_link = p.reference == Reference::per_link;
  const auto& links = energy.topology().links();
  auto law_of = [&](const kernels::AnyLinkLaw& law, const Parameters& q, int i) {
    if (!per_link) return law.force_scaled(q.scale_wlc);
    const double L0_i = (reference.col(links[i][0]) - reference.col(links[i][1])).norm();
    return law.extension_scaled(L0_i / q.L0_nm).force_scaled(q.scale_wlc);
  };
  const double v = value_of(p, m), h = step_of(v);
  Parameters a = p, b = p;
  if (!is_integer(m)) set_value(a, m, v + h), set_value(b, m, v - h);
  const kernels::AnyLinkLaw law = make_link_law(p), law_a = make_link_law(a),
                            law_b = make_link_law(b);
  auto rate_of_link = [&](int i) {
    kernels::Coefficients dc{};
    if (is_integer(m)) {
      dc[4] = 1;
      return dc;
    }
    const auto ca = law_of(law_a, a, i).coefficients(), cb = law_of(law_b, b, i).coefficients();
    for (size_t k = 0; k < dc.size(); ++k) dc[k] = (ca[k] - cb[k]) / (2 * h);
    return dc;
  };
  const kernels::Coefficients dc_global = per_link ? kernels::Coefficients{} : rate_of_link(0);
  for (int i = 0; i < static_cast<int>(links.size()); ++i) {
    const kernels::Coefficients dc = per_link ? rate_of_link(i) : dc_global;
    const Eigen::Vector3d r = x.col(links[i][0]) - x.col(links[i][1]);
    const double L = r.norm();
    const kernels::AnyLinkLaw li = law_of(law, p, i);
    if (!(L < li.max_length()))
      throw Error("parameter derivative: the state is outside the energy's domain: " +
                  describe_infeasibility(energy, x));
    out.value += dot(li.energy_gradient(L), dc);
    // The link's gradient at xa is V'(L) r / L.
    const Eigen::Vector3d gi = (dot(li.tension_gradient(L), dc) / L) * r;
    out.g.col(links[i][0]) += gi;
    out.g.col(links[i][1]) -= gi;
  }
  return out;
}

// The plaquettes (Eq. 7) for theta other than q: their scale's rate, and C_q's relative rate
// d ln V'(L0)/dtheta (the law's coefficients and L0) plus, with the global reference,
// (1 + 2q) d ln L0/dtheta; times the plaquette term per unit scale.
Part plaquette_part(const Energy& energy, const mesh::Points& reference, const mesh::Points& x,
                    const Dependence& d) {
  const Parameters& p = energy.parameters();
  const kernels::AnyLinkLaw law = make_link_law(p);
  double tension, stiffness;
  law.eval(p.L0_nm, tension, &stiffness);
  double dlnC = (dot(law.tension_gradient(p.L0_nm), d.law) + stiffness * d.L0) / tension;
  if (p.reference == Reference::global) dlnC += (1 + 2 * p.q) * d.L0 / p.L0_nm;
  const double factor = d.scale_plaquette + p.scale_plaquette * dlnC;
  if (factor == 0) return zero_part(x);
  return factor * term_at(energy, reference, x, Term::plaquette,
                          [](Parameters& q) { q.scale_plaquette = 1; });
}

// q: C_alpha / A_alpha^q with C_alpha proportional to A0_alpha^q / q, so per plaquette
// dE_alpha/dq = E_alpha (ln(A0_alpha / A_alpha) - 1/q) and dg_alpha/dq = ln(A0_alpha / A_alpha)
// g_alpha, A0_alpha its reference area (the equilateral sqrt(3)/4 L0^2 with the global
// reference).
Part q_part(const Energy& energy, const mesh::Points& reference, const mesh::Points& x) {
  const Parameters& p = energy.parameters();
  const auto& triangles = energy.topology().triangles();
  Part out = zero_part(x);
  for (int t = 0; t < static_cast<int>(triangles.size()); ++t) {
    const auto& f = triangles[t];
    auto area_of = [&](const mesh::Points& y, Eigen::Vector3d* n) {
      const Eigen::Vector3d N =
          Eigen::Vector3d(kernels::area_normal(y.col(f[0]), y.col(f[1]), y.col(f[2])));
      if (n) *n = N.normalized();
      return 0.5 * N.norm();
    };
    Eigen::Vector3d n;
    const double A = area_of(x, &n);
    if (!(A > 0))
      throw Error("parameter derivative: the state is outside the energy's domain: " +
                  describe_infeasibility(energy, x));
    const double A0 = p.reference == Reference::per_link ? area_of(reference, nullptr)
                                                         : std::sqrt(3.0) / 4 * p.L0_nm * p.L0_nm;
    const double C = energy.plaquette_Cq(t), ln = std::log(A0 / A);
    out.value += p.scale_plaquette * kernels::plaquette_energy(C, p.q, A) * (ln - 1 / p.q);
    const double w = p.scale_plaquette * kernels::plaquette_dE_dA(C, p.q, 1 / A) * ln;
    for (int k = 0; k < 3; ++k)
      out.g.col(f[k]) += w * Eigen::Vector3d(kernels::area_gradient(n, x.col(f[(k + 1) % 3]),
                                                                    x.col(f[(k + 2) % 3])));
  }
  return out;
}

// theta0: k [1 - cos(theta - theta0)] = k [1 - cos theta0 cos theta - sin theta0 sin theta] is
// linear in (cos theta0, sin theta0), for Eq. 4 and for Eq. 15's normalized sum: the bending
// term is B(theta0) = K - cos theta0 C - sin theta0 S, and from B at 0 and +-60 degrees (inside
// the range the parameters allow) K = B(60) + B(-60) - B(0), C = K - B(0),
// S = (B(-60) - B(60)) / sqrt 3; dB/dtheta0 = sin theta0 C - cos theta0 S (the same for the
// gradient).
Part theta0_part(const Energy& energy, const mesh::Points& reference, const mesh::Points& x) {
  auto at = [&](double t0) {
    return term_at(energy, reference, x, Term::bending, [t0](Parameters& q) { q.theta0_deg = t0; });
  };
  const Part b0 = at(0), bp = at(60), bm = at(-60);
  const double K = bp.value + bm.value - b0.value, C = K - b0.value,
               S = (bm.value - bp.value) / std::sqrt(3.0);
  const mesh::Points gK = bp.g + bm.g - b0.g, gC = gK - b0.g, gS = (bm.g - bp.g) / std::sqrt(3.0);
  const double t0 = energy.parameters().theta0_deg * units::rad_per_deg;
  return units::rad_per_deg *
         Part{std::sin(t0) * C - std::cos(t0) * S, std::sin(t0) * gC - std::cos(t0) * gS};
}

// A term proportional to its prefactor P (bending: scale k_bend; the constraints: scale k /
// L0^n): dP/dtheta times the term per unit P, taken at scale = k = 1 (P = 1 / L0^n).
Part prefactor_part(const Energy& energy, const mesh::Points& reference, const mesh::Points& x,
                    Term t, double dP, double unit_P) {
  if (dP == 0) return zero_part(x);
  return (dP / unit_P) * term_at(energy, reference, x, t, [t](Parameters& q) {
           if (t == Term::bending) q.scale_bending = q.k_bend_kBT = 1;
           if (t == Term::surface) q.scale_surface = q.k_surface = 1;
           if (t == Term::volume) q.scale_volume = q.k_volume = 1;
         });
}
}  // namespace

const char* to_string(ModelParameter m) {
  return entry(m).name;
}
const char* unit_of(ModelParameter m) {
  return entry(m).unit;
}
double value_of(const Parameters& p, ModelParameter m) {
  return entry(m).get(p);
}
void set_value(Parameters& p, ModelParameter m, double v) {
  entry(m).set(p, v);
}
bool is_integer(ModelParameter m) {
  return m == ModelParameter::hardening_exponent;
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

ParameterDerivative parameter_derivative(const Energy& energy, const mesh::Points& reference,
                                         const mesh::Points& x, ModelParameter which) {
  const Parameters& p = energy.parameters();
  if (which == ModelParameter::scale_inplane && p.scale_wlc != p.scale_plaquette)
    throw Error("parameter derivative: scale_inplane needs scale_wlc (" +
                std::to_string(p.scale_wlc) + ") and scale_plaquette (" +
                std::to_string(p.scale_plaquette) + ") equal");
  const Dependence d = rate(p, which);
  const double L0 = p.L0_nm;
  ParameterDerivative out;
  out.gradient = mesh::Points::Zero(3, x.cols());
  auto add = [&](Term t, const Part& part) {
    out.energy.value[static_cast<int>(t)] += part.value;
    out.gradient += part.g;
  };
  add(Term::wlc, link_part(energy, reference, x, which, d));
  add(Term::plaquette, which == ModelParameter::q ? q_part(energy, reference, x)
                                                  : plaquette_part(energy, reference, x, d));
  if (which == ModelParameter::theta0) add(Term::bending, theta0_part(energy, reference, x));
  add(Term::bending, prefactor_part(energy, reference, x, Term::bending, d.bending, 1));
  add(Term::surface, prefactor_part(energy, reference, x, Term::surface, d.surface, 1 / (L0 * L0)));
  add(Term::volume,
      prefactor_part(energy, reference, x, Term::volume, d.volume, 1 / (L0 * L0 * L0)));
  return out;
}

mesh::Points parameter_gradient(const Energy& energy, const mesh::Points& reference,
                                const mesh::Points& x, ModelParameter which) {
  return parameter_derivative(energy, reference, x, which).gradient;
}

std::array<mesh::Points, kNumTerms> term_gradients(const Energy& energy,
                                                   const mesh::Points& reference,
                                                   const mesh::Points& x) {
  std::array<mesh::Points, kNumTerms> g;
  for (int t = 0; t < kNumTerms; ++t) {
    const Term term = static_cast<Term>(t);
    g[t] = mesh::Points::Zero(3, x.cols());
    if (term == Term::load)
      for (const PointLoad& l : energy.loads()) g[t].col(l.vertex) -= l.force;
    else if (energy.active(term))
      g[t] = term_at(energy, reference, x, term, [](Parameters&) {}).g;
  }
  return g;
}

}  // namespace erythro::core
