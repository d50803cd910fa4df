#include "core/energy.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <type_traits>
#include <variant>

#include "base/error.hpp"
#include "core/units.hpp"

namespace erythro::core {

const char* to_string(Term t) {
  static const char* names[] = {"wlc", "plaquette", "bending", "surface", "volume", "load"};
  return names[static_cast<int>(t)];
}

double EnergyTerms::total() const {
  if (!feasible) return std::numeric_limits<double>::infinity();
  double s = 0;
  for (double v : value) s += v;
  return s;
}

double stress_free_Cq(const Parameters& p) {
  // Energy per plaquette of the equilateral network under uniform dilation L = s L0: each
  // plaquette owns 3/2 links, so e(s) = 3/2 V(s L0) + C_q / (s^2 A0)^q. Stress-free at s = 1:
  // 3/2 V'(L0) L0 = 2 q C_q / A0^q. Only V'(L0) depends on the link law.
  const double A0 = std::sqrt(3.0) / 4.0 * p.L0_nm * p.L0_nm;
  return 3.0 * make_link_law(p).tension(p.L0_nm) * p.L0_nm * std::pow(A0, p.q) / (4.0 * p.q);
}

Energy::Energy(const mesh::Topology& topology, const Parameters& params,
               const mesh::Points& reference, std::vector<PointLoad> loads)
    : topology_(&topology), params_(params), loads_(std::move(loads)) {
  params_.validate();
  const int nv = topology.num_vertices();
  if (reference.cols() != nv)
    throw Error("energy: the reference geometry has " + std::to_string(reference.cols()) +
                " vertices, the network " + std::to_string(nv));
  for (const auto& l : loads_) {
    if (l.vertex < 0 || l.vertex >= nv)
      throw Error("energy: a load acts on vertex " + std::to_string(l.vertex) +
                  ", which does not exist");
    if (!l.force.allFinite())
      throw Error("energy: the load on vertex " + std::to_string(l.vertex) + " is not finite");
  }
  const Parameters& p = params_;
  auto set = [this](Term t, bool on) { active_[static_cast<int>(t)] = on; };
  set(Term::wlc, p.scale_wlc > 0);
  set(Term::plaquette, p.scale_plaquette > 0);
  set(Term::bending, p.scale_bending > 0 && p.k_bend_kBT > 0);
  set(Term::surface, p.scale_surface > 0 && p.k_surface > 0);
  set(Term::volume, p.scale_volume > 0 && p.k_volume > 0);
  set(Term::load, !loads_.empty());

  surface_ = kernels::surface_constraint(
      p.scale_surface * p.k_surface, units::kBT, p.L0_nm,
      p.area_desired_nm2 ? *p.area_desired_nm2 : mesh::total_area(topology, reference));
  volume_ = kernels::volume_constraint(
      p.scale_volume * p.k_volume, units::kBT, p.L0_nm,
      p.volume_desired_nm3 ? *p.volume_desired_nm3 : mesh::enclosed_volume(topology, reference));
  kBT_over_p_ = units::kBT / p.p_nm;
  law_ = make_link_law(p);
  law_term_ = law_.force_scaled(p.scale_wlc);
  lmax_ = law_.max_length();  // the WLC's is p.lmax_nm()
  Cq_ = stress_free_Cq(p);
  k_bend_ = p.k_bend_kBT * units::kBT * p.scale_bending;
  cos_t0_ = std::cos(p.theta0_deg * units::rad_per_deg);
  sin_t0_ = std::sin(p.theta0_deg * units::rad_per_deg);

  if (p.reference == Reference::per_link) {
    // Each link is stress-free at its own reference length; each plaquette's C_q follows from
    // the same dilation condition as stress_free_Cq, each link shared by two plaquettes:
    // d/ds [sum_{i in alpha} V_i(s L0_i)/2 + C_alpha / (s^2 A0_alpha)^q] = 0 at s = 1, i.e.
    //   sum_{i in alpha} V_i'(L0_i) L0_i / 2 = 2 q C_alpha / A0_alpha^q.
    // Link i follows the law stretched along its extension axis by s_i = L0_i / L0, so
    // V_i'(L0_i) = V'(L0) > 0 whatever the law (for the WLC: the same p, Lmax_i = lmax_ratio L0_i).
    const auto& links = topology.links();
    const bool wlc = p.link_law == LinkLaw::wlc;
    lmax_per_link_.resize(links.size());
    if (wlc) {
      inv_lmax_per_link_.resize(links.size());
    } else {
      ext_scale_.resize(links.size());
      inv_ext_scale_.resize(links.size());
    }
    std::vector<double> work(links.size());  // V_i'(L0_i) L0_i
    for (size_t i = 0; i < links.size(); ++i) {
      const double L0 = (reference.col(links[i][0]) - reference.col(links[i][1])).norm();
      if (!(L0 > 0))
        throw Error("energy: link " + std::to_string(i) +
                    " has zero length in the reference geometry");
      if (wlc) {
        lmax_per_link_[i] = p.lmax_ratio * L0;
        inv_lmax_per_link_[i] = 1.0 / lmax_per_link_[i];
        work[i] = kernels::Wlc{kBT_over_p_, lmax_per_link_[i]}.tension(L0) * L0;
      } else {
        ext_scale_[i] = L0 / p.L0_nm;
        inv_ext_scale_[i] = p.L0_nm / L0;
        lmax_per_link_[i] = ext_scale_[i] * lmax_;
        work[i] = law_.tension(L0 * inv_ext_scale_[i]) * L0;
      }
    }
    Cq_per_triangle_.resize(topology.num_triangles());
    for (int t = 0; t < topology.num_triangles(); ++t) {
      const auto& f = topology.triangles()[t];
      const double A0 =
          0.5 * kernels::area_normal(reference.col(f[0]), reference.col(f[1]), reference.col(f[2]))
                    .norm();
      // A (nearly) degenerate reference triangle would give its plaquette a C_q of rounding
      // noise, and forces of 1e13 pN on the solver's first step: refuse it. The threshold is far
      // below any triangle a network has (1e-8 of the equilateral area still relaxes cleanly;
      // bench/stress_study).
      double longest = 0;
      for (int l : topology.triangle_links()[t])
        longest =
            std::max(longest, (reference.col(links[l][0]) - reference.col(links[l][1])).norm());
      const double equilateral = std::sqrt(3.0) / 4 * longest * longest;
      if (!(A0 > 1e-10 * equilateral)) {
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "energy: triangle %d (%d, %d, %d) is degenerate in the reference geometry "
                      "(area %.3g nm^2, %.2g of the equilateral triangle on its longest link): "
                      "its stress-free C_q (Eq. 7) is undefined",
                      t, f[0], f[1], f[2], A0, A0 / equilateral);
        throw Error(buf);
      }
      double sum = 0;
      for (int l : topology.triangle_links()[t]) sum += 0.5 * work[l];
      Cq_per_triangle_[t] = sum * std::pow(A0, p.q) / (2.0 * p.q);
    }
  }
  threads_ = std::clamp(omp_get_max_threads(), 1, kChunks);
  build_chunks();
}

void Energy::set_threads(int threads) {
  threads_ = std::clamp(threads, 1, kChunks);
}

void Energy::link_derivatives(int i, double L, double& tension, double& stiffness) const {
  if (params_.link_law == LinkLaw::wlc) {
    const kernels::Wlc w{kBT_over_p_ * params_.scale_wlc, link_lmax(i)};
    w.eval(L, tension, &stiffness);
  } else if (ext_scale_.empty()) {
    law_term_.eval(L, tension, &stiffness);
  } else {
    // V_i(L) = s_i V(L / s_i): V_i' = V'(L / s_i), V_i'' = V''(L / s_i) / s_i.
    law_term_.eval(L * inv_ext_scale_[i], tension, &stiffness);
    stiffness *= inv_ext_scale_[i];
  }
}

void Energy::build_chunks() {
  // Elements are split into kChunks contiguous ranges (links and hinges share an index); each
  // chunk accumulates its gradient in a buffer covering just the vertices it touches. The
  // Topology lists links and plaquettes by their smallest vertex, so with a locality-ordered
  // numbering (mesh::reorder_for_locality) the windows barely overlap and the buffers add up to
  // little more than one gradient.
  const mesh::Topology& top = *topology_;
  const int nl = top.num_links(), nt = top.num_triangles();
  for (int c = 0; c < kChunks; ++c) {
    Chunk& k = chunks_[c];
    k.l0 = static_cast<int>(int64_t(nl) * c / kChunks);
    k.l1 = static_cast<int>(int64_t(nl) * (c + 1) / kChunks);
    k.t0 = static_cast<int>(int64_t(nt) * c / kChunks);
    k.t1 = static_cast<int>(int64_t(nt) * (c + 1) / kChunks);
    int lo = top.num_vertices(), hi = -1;
    auto touch = [&](int v) { lo = std::min(lo, v), hi = std::max(hi, v); };
    for (int i = k.l0; i < k.l1; ++i) {
      const auto& h = top.hinges()[i];
      touch(h.a), touch(h.b), touch(h.c), touch(h.d);
    }
    for (int t = k.t0; t < k.t1; ++t)
      for (int v : top.triangles()[t]) touch(v);
    if (hi < lo) lo = hi = 0;  // an empty chunk (tiny networks)
    k.wlo = lo;
    k.whi = hi;
  }
}

namespace {

inline const Vec3& at(const Vec3* x, int v) {
  return x[v];
}
inline void add(Vec3* g, int v, const Vec3& d) {
  g[v] += d;
}

// What one evaluation's element loops need, as plain pointers and constants. The loops live in
// the functions below, not in the OpenMP region itself: there the compiler would have to
// reload every shared pointer after each store.
struct Context {
  const Vec3* x;  // positions, one 256-bit record per junction
  const mesh::Triangle* tris;
  const mesh::Link* links;
  const mesh::Hinge* hinges;
  const std::array<int, 3>* tri_links;
  double* tri;                               // per plaquette: N (3), 1/|N|
  double* dplaq;                             // per plaquette: scaled dE_plaquette/dA
  double* hinge_bend;                        // Eq. 15: b_h per hinge
  const double *Cq_t, *lmax_i, *inv_lmax_i;  // per element, or null for the global values
  double Cq, q, scale_plaquette, lmax, inv_lmax, wlc_prefactor, k_bend, cos_t0, sin_t0;
  const kernels::AnyLinkLaw* law;   // the link law, scale_wlc applied
  const double *ext_s, *inv_ext_s;  // per link s_i = L0_i / L0 (laws other than the WLC), or null
  bool on_wlc, on_plaq, on_bend, eq15;
};

struct TriangleSums {
  double area = 0, volume = 0, plaquette = 0;
  bool bad = false;
};

// Pass 1: plaquette geometry, area, volume and the plaquette energy of Eq. 7.
TriangleSums triangle_geometry(const Context& k, int t0, int t1) {
  const Vec3* __restrict x = k.x;
  double* __restrict tri = k.tri;
  const mesh::Triangle* tris = k.tris;
  const double* Cq_t = k.Cq_t;
  const double Cq = k.Cq, q = k.q;
  const bool on_plaq = k.on_plaq;
  TriangleSums s;
  for (int t = t0; t < t1; ++t) {
    const Vec3 x0 = at(x, tris[t][0]), x1 = at(x, tris[t][1]), x2 = at(x, tris[t][2]);
    const Vec3 N = kernels::area_normal(x0, x1, x2);
    const double nn = N.norm();
    s.bad |= !(nn > 0 && nn < std::numeric_limits<double>::infinity());
    const double inv = 1.0 / nn;
    tri[4 * t] = N[0], tri[4 * t + 1] = N[1], tri[4 * t + 2] = N[2], tri[4 * t + 3] = inv;
    s.area += 0.5 * nn;
    s.volume += kernels::volume_element(x0, x1, x2);
    if (on_plaq) {
      const double C = Cq_t ? Cq_t[t] : Cq;
      s.plaquette += kernels::plaquette_energy(C, q, 0.5 * nn);
      k.dplaq[t] = k.scale_plaquette * kernels::plaquette_dE_dA(C, q, 2.0 * inv);
    }
  }
  return s;
}

// Eq. 15's normalization W = sum_h A_alpha A_beta.
double hinge_weight_sum(const Context& k, int l0, int l1) {
  const double* tri = k.tri;
  double w = 0;
  for (int h = l0; h < l1; ++h)
    w += kernels::eq15_weight(tri[4 * k.hinges[h].alpha + 3], tri[4 * k.hinges[h].beta + 3]);
  return w;
}

struct LinkSums {
  double wlc = 0, bending = 0, b15 = 0;
  bool bad = false;
};

// Coefficients of the plaquette gradients: dF/dA_alpha = c_surf + dE_plaquette/dA_alpha and
// dF/dOmega = c_vol (Eqs. 2, 3, 7).
struct TriangleCoefficients {
  bool on = false;
  double c_surf = 0, c_vol = 0;
};

// The link term of pass 2: V(L) and dV/dL of link i and 1/L, false outside the law's domain.
// The WLC (Eq. 9), the paper's law and the default, has its own fast path: one division gives
// both 1/L and 1/(1 - x).
struct WlcLinkTerm {
  const double *lmax_i, *inv_lmax_i;  // per link, or null for the global values
  double lmax, inv_lmax, prefactor;
  bool operator()(int i, double L, double& v, double& tension, double& inv_L) const {
    const double xi = L * (inv_lmax_i ? inv_lmax_i[i] : inv_lmax);
    if (!(xi < 1.0)) return false;
    const double inv = 1.0 / (L * (1.0 - xi));
    inv_L = inv * (1.0 - xi);
    const kernels::Wlc w{prefactor, lmax_i ? lmax_i[i] : lmax};
    v = w.at(xi, inv * L, tension);
    return true;
  }
};
// Any other law, with the per-link reference as a stretch of its extension axis:
// V_i(L) = s_i V(L / s_i), dV_i/dL = V'(L / s_i).
template <class Law>
struct ScaledLinkTerm {
  Law law;
  const double *s_i, *inv_s_i;  // per link, or null for s_i = 1
  double lmax;                  // the law's, before the per-link stretch
  bool operator()(int i, double L, double& v, double& tension, double& inv_L) const {
    inv_L = 1.0 / L;
    if (!s_i) {
      if (!(L < lmax)) return false;
      v = law.eval(L, tension);
      return true;
    }
    const double u = L * inv_s_i[i];
    if (!(u < lmax)) return false;
    v = s_i[i] * law.eval(u, tension);
    return true;
  }
};

// Pass 2: links (the link law, Eq. 9 by default) and hinges (Eq. 4 or 15; hinge i shares link
// i), gradients into the chunk's window g (vertices from wlo), if g is not null. Each
// plaquette's vertex is opposite exactly one of its links, so the loop also scatters the area
// and volume gradients of the two plaquettes of each link to the two apexes c and d:
//   dA_alpha/dx_c = n_alpha x e / 2,  dA_beta/dx_d = -n_beta x e / 2,  dOmega/dx = N/6.
// Instantiated per link law (links_and_hinges_with below).
template <class LinkTerm>
inline LinkSums links_and_hinges(const Context& k, const LinkTerm& link_term, int l0, int l1,
                                 Vec3* __restrict g, int wlo, double scale15,
                                 const TriangleCoefficients& tc) {
  const Vec3* __restrict x = k.x;
  const double* __restrict tri = k.tri;
  const mesh::Link* links = k.links;
  const mesh::Hinge* hinges = k.hinges;
  const bool on_wlc = k.on_wlc, on_bend = k.on_bend, eq15 = k.eq15;
  const bool tri_grad = g && tc.on, use_hinge = on_bend || tri_grad;
  const double vol6 = tc.c_vol / 6.0;
  const double* dplaq = k.on_plaq ? k.dplaq : nullptr;
  auto dF_dA = [&](int t) { return dplaq ? tc.c_surf + dplaq[t] : tc.c_surf; };
  LinkSums s;
  for (int i = l0; i < l1; ++i) {
    const int a = links[i][0], b = links[i][1];
    const Vec3 xa = at(x, a), xb = at(x, b);
    const Vec3 e = xb - xa;
    const double L = std::sqrt(e.squaredNorm());
    if (!(L > 0)) {
      s.bad = true;  // coincident junctions
      break;
    }
    double inv_L;
    Vec3 ga = Vec3::Zero(), gb = Vec3::Zero();
    if (on_wlc) {
      double v, tension;
      if (!link_term(i, L, v, tension, inv_L)) {
        s.bad = true;
        break;
      }
      s.wlc += v;
      ga = (-tension * inv_L) * e;  // dV/dxa = V'(L) (xa - xb)/L
      gb = -ga;
    } else {
      inv_L = 1.0 / L;
    }
    if (use_hinge) {
      const mesh::Hinge& h = hinges[i];
      double inv_a, inv_b;  // 1/|N| of alpha and beta
      const Vec3 Na = Vec3::load(tri + 4 * h.alpha, inv_a),
                 Nb = Vec3::load(tri + 4 * h.beta, inv_b);
      // The gradients at the apexes are s_c Na + t_c (Na x e) and s_d Nb + t_d (Nb x e): bending
      // along the normals, area in the plane, volume along the normals again.
      double s_c = 0, s_d = 0, t_c = 0, t_d = 0;
      if (on_bend) {
        const Vec3 uc = at(x, h.c) - xa, ud = at(x, h.d) - xa;
        const kernels::HingeAngle ang =
            kernels::hinge_angle(e, L, inv_L, uc, ud, Na, inv_a, Nb, inv_b);
        double dE;
        const double bend =
            kernels::hinge_bending(k.k_bend, k.cos_t0, k.sin_t0, ang.cos_theta, ang.sin_theta, dE);
        double weight = 1.0;
        if (eq15) {
          const double w = kernels::eq15_weight(inv_a, inv_b);  // A_alpha A_beta
          k.hinge_bend[i] = bend;
          s.b15 += bend * w;
          weight = scale15 * w;
        } else {
          s.bending += bend;
        }
        if (g) {
          const double sc = weight * dE;
          s_c = sc * ang.coef_c;
          s_d = sc * ang.coef_d;
          // d/dxa = (p_c - 1) d/dxc + (p_d - 1) d/dxd, d/dxb = -p_c d/dxc - p_d d/dxd.
          const Vec3 Gc = s_c * Na, Gd = s_d * Nb;
          ga += (ang.proj_c - 1.0) * Gc + (ang.proj_d - 1.0) * Gd;
          gb -= ang.proj_c * Gc + ang.proj_d * Gd;
        }
      }
      Vec3 gc, gd;
      if (tri_grad) {
        t_c = 0.5 * dF_dA(h.alpha) * inv_a;
        t_d = -0.5 * dF_dA(h.beta) * inv_b;
        gc = (s_c + vol6) * Na + t_c * Na.cross(e);
        gd = (s_d + vol6) * Nb + t_d * Nb.cross(e);
      } else {
        gc = s_c * Na;
        gd = s_d * Nb;
      }
      if (g) {
        add(g, h.c - wlo, gc);
        add(g, h.d - wlo, gd);
      }
    }
    if (g) {
      add(g, a - wlo, ga);
      add(g, b - wlo, gb);
    }
  }
  return s;
}

// Pass 2 for one link law, out of line: the element loop is inlined here with its link term as
// a local object, so the term's constants stay in registers, and the WLC's loop compiles the
// same whichever other laws exist (checked with bench/energy_instructions).
template <class LinkTerm>
[[gnu::noinline]] LinkSums links_and_hinges_with(const Context& k, const LinkTerm& term, int l0,
                                                 int l1, Vec3* __restrict g, int wlo,
                                                 double scale15, const TriangleCoefficients& tc) {
  const LinkTerm local = term;
  return links_and_hinges(k, local, l0, l1, g, wlo, scale15, tc);
}

// Pass 2 with the link term of the Energy's law.
LinkSums links_and_hinges(const Context& k, int l0, int l1, Vec3* __restrict g, int wlo,
                          double scale15, const TriangleCoefficients& tc) {
  const auto& law = k.law->variant();
  auto scaled = [&](const auto& w) {
    using Law = std::decay_t<decltype(w)>;
    const ScaledLinkTerm<Law> t{w, k.ext_s, k.inv_ext_s, w.max_length()};
    return links_and_hinges_with(k, t, l0, l1, g, wlo, scale15, tc);
  };
  if (const auto* w = std::get_if<kernels::Fene>(&law)) return scaled(*w);
  if (const auto* w = std::get_if<kernels::WlcHardening>(&law)) return scaled(*w);
  if (const auto* w = std::get_if<kernels::Tabulated>(&law)) return scaled(*w);
  const WlcLinkTerm t{k.lmax_i, k.inv_lmax_i, k.lmax, k.inv_lmax, k.wlc_prefactor};
  return links_and_hinges_with(k, t, l0, l1, g, wlo, scale15, tc);
}

// Pass 3, Eq. 15 only: the dependence of its weights w_h = A_alpha A_beta and their mean on
// the areas, sum_h dF/dw_h grad w_h, gathered per plaquette over its three hinges.
void eq15_weight_gradient(const Context& k, int t0, int t1, Vec3* __restrict g, int wlo,
                          const kernels::Eq15Normalization& eq15) {
  const Vec3* __restrict x = k.x;
  const double* __restrict tri = k.tri;
  const mesh::Triangle* tris = k.tris;
  for (int t = t0; t < t1; ++t) {
    double dF_dA = 0;
    for (int l : k.tri_links[t]) {
      const mesh::Hinge& h = k.hinges[l];
      const int other = h.alpha == t ? h.beta : h.alpha;
      dF_dA += eq15.dF_dweight(k.hinge_bend[l]) * kernels::eq15_weight_dA(tri[4 * other + 3]);
    }
    const auto& f = tris[t];
    const Vec3 n = tri[4 * t + 3] * Vec3(tri[4 * t], tri[4 * t + 1], tri[4 * t + 2]);
    const Vec3 x0 = at(x, f[0]), x1 = at(x, f[1]), x2 = at(x, f[2]);
    add(g, f[0] - wlo, dF_dA * kernels::area_gradient(n, x1, x2));
    add(g, f[1] - wlo, dF_dA * kernels::area_gradient(n, x2, x0));
    add(g, f[2] - wlo, dF_dA * kernels::area_gradient(n, x0, x1));
  }
}

}  // namespace

EnergyTerms Energy::evaluate(const mesh::Points& xm, mesh::Points* gradient) const {
  const mesh::Topology& top = *topology_;
  const int nv = top.num_vertices(), nt = top.num_triangles(), nl = top.num_links();
  if (xm.cols() != nv)
    throw Error("energy: positions have " + std::to_string(xm.cols()) + " vertices, the network " +
                std::to_string(nv));
  const bool want_grad = gradient != nullptr;
  Context k;
  k.on_wlc = active(Term::wlc);
  k.on_plaq = active(Term::plaquette);
  k.on_bend = active(Term::bending);
  k.eq15 = k.on_bend && params_.bending == BendingModel::eq15;
  const bool on_surf = active(Term::surface), on_vol = active(Term::volume);
  // Plaquette geometry is needed by every term but the links and the loads.
  const bool need_tri = k.on_plaq || k.on_bend || on_surf || on_vol;
  if (need_tri) s_.tri.resize(nt);
  if (k.on_plaq) s_.dplaq.resize(nt);
  if (k.eq15) s_.hinge_bend.resize(nl);
  // Positions padded to (x, y, z, 0): a junction is one aligned load, a gradient one add.
  s_.x.resize(nv);
  double* xp = reinterpret_cast<double*>(s_.x.data());
  for (int v = 0; v < nv; ++v)
    for (int c = 0; c < 4; ++c) xp[4 * v + c] = c < 3 ? xm(c, v) : 0.0;
  k.x = s_.x.data();
  k.tris = top.triangles().data();
  k.links = top.links().data();
  k.hinges = top.hinges().data();
  k.tri_links = top.triangle_links().data();
  k.tri = reinterpret_cast<double*>(s_.tri.data());  // 32-byte aligned records of 4
  k.dplaq = s_.dplaq.data();
  k.hinge_bend = s_.hinge_bend.data();
  k.Cq_t = Cq_per_triangle_.empty() ? nullptr : Cq_per_triangle_.data();
  k.lmax_i = lmax_per_link_.empty() ? nullptr : lmax_per_link_.data();
  k.inv_lmax_i = inv_lmax_per_link_.empty() ? nullptr : inv_lmax_per_link_.data();
  k.Cq = Cq_;
  k.q = params_.q;
  k.scale_plaquette = params_.scale_plaquette;
  k.lmax = lmax_;
  k.inv_lmax = 1.0 / lmax_;
  k.wlc_prefactor = kBT_over_p_ * params_.scale_wlc;  // V is linear in kBT/p
  k.law = &law_term_;
  k.ext_s = ext_scale_.empty() ? nullptr : ext_scale_.data();
  k.inv_ext_s = inv_ext_scale_.empty() ? nullptr : inv_ext_scale_.data();
  k.k_bend = k_bend_;
  k.cos_t0 = cos_t0_;
  k.sin_t0 = sin_t0_;
  if (want_grad) {
    gradient->resize(3, nv);
    for (int c = 0; c < kChunks; ++c)
      s_.grad[c].resize(size_t(chunks_[c].whi - chunks_[c].wlo + 1));
  }

  // Per-chunk partial sums, added in chunk order afterwards (deterministic).
  std::array<TriangleSums, kChunks> tsum;
  std::array<LinkSums, kChunks> lsum;
  std::array<double, kChunks> wsum{};
  double area = 0, volume = 0, c_surf = 0, c_vol = 0;
  kernels::Eq15Normalization eq15{double(nl), 0.0};
  TriangleCoefficients tc;
  bool feasible = true;
  const int threads = nv > 2000 ? threads_ : 1;

#pragma omp parallel num_threads(threads)
  {
    if (need_tri) {
#pragma omp for schedule(static)
      for (int c = 0; c < kChunks; ++c)
        tsum[c] = triangle_geometry(k, chunks_[c].t0, chunks_[c].t1);
#pragma omp single
      {
        for (int c = 0; c < kChunks; ++c) {
          area += tsum[c].area;
          volume += tsum[c].volume;
          feasible = feasible && !tsum[c].bad;
        }
        if (on_surf) c_surf = surface_.dF_dQ(area);
        if (on_vol) c_vol = volume_.dF_dQ(volume);
        tc = {k.on_plaq || on_surf || on_vol, c_surf, c_vol};
      }
    }
    if (feasible && k.eq15) {
#pragma omp for schedule(static)
      for (int c = 0; c < kChunks; ++c) wsum[c] = hinge_weight_sum(k, chunks_[c].l0, chunks_[c].l1);
#pragma omp single
      for (int c = 0; c < kChunks; ++c) eq15.W += wsum[c];
    }
    const double scale15 = k.eq15 ? eq15.dF_dB() : 1.0;  // H / W of Eq. 15

    if (feasible && (k.on_wlc || k.on_bend || want_grad)) {  // links, hinges, plaquette gradients
#pragma omp for schedule(static)
      for (int c = 0; c < kChunks; ++c) {
        Vec3* g = want_grad ? s_.grad[c].data() : nullptr;
        if (g) std::fill(s_.grad[c].begin(), s_.grad[c].end(), Vec3::Zero());
        lsum[c] = links_and_hinges(k, chunks_[c].l0, chunks_[c].l1, g, chunks_[c].wlo, scale15, tc);
      }
#pragma omp single
      for (int c = 0; c < kChunks; ++c) {
        feasible = feasible && !lsum[c].bad;
        eq15.B += lsum[c].b15;
      }
    }

    if (feasible && want_grad && k.eq15) {
#pragma omp for schedule(static)
      for (int c = 0; c < kChunks; ++c)
        eq15_weight_gradient(k, chunks_[c].t0, chunks_[c].t1, s_.grad[c].data(), chunks_[c].wlo,
                             eq15);
    }

    // Reduction of the chunk windows in fixed chunk order.
    if (feasible && want_grad) {
      double* out = gradient->data();
#pragma omp for schedule(static)
      for (int v = 0; v < nv; ++v) {
        Vec3 sum = Vec3::Zero();
        for (int c = 0; c < kChunks; ++c) {
          const Chunk& ch = chunks_[c];
          if (v >= ch.wlo && v <= ch.whi) sum += s_.grad[c][v - ch.wlo];
        }
        const double s0 = sum[0], s1 = sum[1], s2 = sum[2];
        out[3 * v] = s0, out[3 * v + 1] = s1, out[3 * v + 2] = s2;
      }
    }
  }

  EnergyTerms e;
  e.feasible = feasible;
  if (!feasible) return e;
  for (int c = 0; c < kChunks; ++c) {
    e.value[int(Term::wlc)] += lsum[c].wlc;
    e.value[int(Term::plaquette)] += tsum[c].plaquette;
    e.value[int(Term::bending)] += lsum[c].bending;
  }
  e.value[int(Term::plaquette)] *= params_.scale_plaquette;
  if (k.eq15) e.value[int(Term::bending)] = eq15.energy();
  if (on_surf) e.value[int(Term::surface)] = surface_.energy(area);
  if (on_vol) e.value[int(Term::volume)] = volume_.energy(volume);
  for (const auto& l : loads_) {
    e.value[int(Term::load)] += kernels::dead_load(l.force, xm.col(l.vertex));
    if (want_grad) gradient->col(l.vertex) -= l.force;  // d(-f.x)/dx
  }
  if (!std::isfinite(e.total())) e.feasible = false;
  return e;
}

}  // namespace erythro::core

namespace erythro::core {

std::vector<PointLoad> tweezers_loads(const mesh::Points& x, double total_force_pN,
                                      double fraction) {
  const kernels::TweezersGrip grip = kernels::tweezers_grip(x, fraction);
  if (!std::isfinite(total_force_pN))
    throw Error("tweezers load: the force is not a finite number");
  const double f = grip.force_per_vertex(total_force_pN);
  std::vector<PointLoad> loads;
  for (int v : grip.plus) loads.push_back({v, {f, 0, 0}});
  for (int v : grip.minus) loads.push_back({v, {-f, 0, 0}});
  return loads;
}

std::string describe_infeasibility(const Energy& energy, const mesh::Points& x) {
  const auto& top = energy.topology();
  for (int v = 0; v < x.cols(); ++v)
    if (!x.col(v).allFinite()) return "vertex " + std::to_string(v) + " has a non-finite position";
  for (int t = 0; t < top.num_triangles(); ++t) {
    const auto& f = top.triangles()[t];
    if (!(kernels::area_normal(x.col(f[0]), x.col(f[1]), x.col(f[2])).norm() > 0))
      return "plaquette " + std::to_string(t) + " has zero area";
  }
  for (int i = 0; i < top.num_links(); ++i) {
    const auto& l = top.links()[i];
    const double L = (x.col(l[0]) - x.col(l[1])).norm();
    if (!(L > 0))
      return "link " + std::to_string(i) + " (" + std::to_string(l[0]) + "-" +
             std::to_string(l[1]) + ") has zero length (coincident junctions)";
    if (energy.active(Term::wlc)) {
      const double lmax = energy.link_lmax(i);
      if (!(L < lmax)) {
        const LinkLaw law = energy.parameters().link_law;
        return "link " + std::to_string(i) + " (" + std::to_string(l[0]) + "-" +
               std::to_string(l[1]) + ") has length " + std::to_string(L) +
               " nm, at or beyond Lmax = " + std::to_string(lmax) + " nm, where the " +
               (law == LinkLaw::wlc ? std::string("WLC energy (Eq. 9)")
                                    : std::string(to_string(law)) + " link energy") +
               " is infinite";
      }
    }
  }
  return {};
}

}  // namespace erythro::core
