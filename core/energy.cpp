#include "core/energy.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/units.hpp"
#include "mesh/error.hpp"

namespace erythro::core {

using kernels::Vec3;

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
  // 3/2 V'(L0) L0 = 2 q C_q / A0^q.
  const kernels::Wlc w{units::kBT / p.p_nm, p.lmax_nm()};
  const double A0 = std::sqrt(3.0) / 4.0 * p.L0_nm * p.L0_nm;
  return 3.0 * w.tension(p.L0_nm) * p.L0_nm * std::pow(A0, p.q) / (4.0 * p.q);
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

  area_desired_ = p.area_desired_nm2 ? *p.area_desired_nm2 : mesh::total_area(topology, reference);
  volume_desired_ =
      p.volume_desired_nm3 ? *p.volume_desired_nm3 : mesh::enclosed_volume(topology, reference);
  kBT_over_p_ = units::kBT / p.p_nm;
  lmax_ = p.lmax_nm();
  Cq_ = stress_free_Cq(p);
  k_bend_ = p.k_bend_kBT * units::kBT * p.scale_bending;
  cos_t0_ = std::cos(p.theta0_deg * units::rad_per_deg);
  sin_t0_ = std::sin(p.theta0_deg * units::rad_per_deg);

  if (p.reference == Reference::per_link) {
    // Each link is stress-free at its own reference length; each plaquette's C_q follows from
    // the same dilation condition as stress_free_Cq, each link shared by two plaquettes:
    // d/ds [sum_{i in alpha} V_i(s L0_i)/2 + C_alpha / (s^2 A0_alpha)^q] = 0 at s = 1, i.e.
    //   sum_{i in alpha} V_i'(L0_i) L0_i / 2 = 2 q C_alpha / A0_alpha^q.
    const auto& links = topology.links();
    lmax_per_link_.resize(links.size());
    std::vector<double> work(links.size());  // V_i'(L0_i) L0_i
    for (size_t i = 0; i < links.size(); ++i) {
      const double L0 = (reference.col(links[i][0]) - reference.col(links[i][1])).norm();
      if (!(L0 > 0))
        throw Error("energy: link " + std::to_string(i) +
                    " has zero length in the reference geometry");
      lmax_per_link_[i] = p.lmax_ratio * L0;
      work[i] = kernels::Wlc{kBT_over_p_, lmax_per_link_[i]}.tension(L0) * L0;
    }
    Cq_per_triangle_.resize(topology.num_triangles());
    for (int t = 0; t < topology.num_triangles(); ++t) {
      const auto& f = topology.triangles()[t];
      const double A0 =
          0.5 * kernels::area_normal(reference.col(f[0]), reference.col(f[1]), reference.col(f[2]))
                    .norm();
      double sum = 0;
      for (int l : topology.triangle_links()[t]) sum += 0.5 * work[l];
      Cq_per_triangle_[t] = sum * std::pow(A0, p.q) / (2.0 * p.q);
    }
  }
  threads_ = std::clamp(omp_get_max_threads(), 1, kChunks);
}

void Energy::set_threads(int threads) {
  threads_ = std::clamp(threads, 1, kChunks);
}

namespace {

inline Vec3 at(const double* x, int v) {
  return Vec3(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
}
inline void add(double* g, int v, const Vec3& d) {
  g[3 * v] += d[0];
  g[3 * v + 1] += d[1];
  g[3 * v + 2] += d[2];
}
// The half-open range of elements that chunk c of kChunks owns.
inline std::pair<int, int> chunk_range(int n, int c, int chunks) {
  return {static_cast<int>(int64_t(n) * c / chunks),
          static_cast<int>(int64_t(n) * (c + 1) / chunks)};
}

}  // namespace

EnergyTerms Energy::evaluate(const mesh::Points& xm, mesh::Points* gradient) const {
  const mesh::Topology& top = *topology_;
  const int nv = top.num_vertices(), nt = top.num_triangles(), nl = top.num_links();
  if (xm.cols() != nv)
    throw Error("energy: positions have " + std::to_string(xm.cols()) + " vertices, the network " +
                std::to_string(nv));
  const bool want_grad = gradient != nullptr;
  const bool on_wlc = active(Term::wlc), on_plaq = active(Term::plaquette),
             on_bend = active(Term::bending), on_surf = active(Term::surface),
             on_vol = active(Term::volume);
  const bool eq15 = on_bend && params_.bending == BendingModel::eq15;
  const double q = params_.q;
  const double* x = xm.data();
  const auto* tris = top.triangles().data();
  const auto* links = top.links().data();
  const auto* hinges = top.hinges().data();

  s_.n_unit.resize(3 * size_t(nt));
  s_.n_norm.resize(nt);
  if (eq15) s_.hinge_bend.resize(nl);
  double* n_unit = s_.n_unit.data();
  double* n_norm = s_.n_norm.data();
  double* hinge_bend = s_.hinge_bend.data();
  if (want_grad) {
    gradient->resize(3, nv);
    for (auto& g : s_.grad) g.resize(3, nv);
  }

  // Per-chunk partial results, summed in chunk order afterwards (deterministic).
  enum { kArea, kVolume, kPlaq, kWlc, kBend, kW15, kB15, kBad, kSlots };
  double part[kChunks][kSlots] = {};
  double area = 0, volume = 0, c_surf = 0, c_vol = 0, W15 = 0, B15 = 0;
  bool feasible = true;
  const int threads = nv > 2000 ? threads_ : 1;

#pragma omp parallel num_threads(threads)
  {
    // Pass 1: plaquette geometry (unit normal, |N| = 2A), area, volume, plaquette energy.
#pragma omp for schedule(static)
    for (int c = 0; c < kChunks; ++c) {
      auto [t0, t1] = chunk_range(nt, c, kChunks);
      double* P = part[c];
      for (int t = t0; t < t1; ++t) {
        const Vec3 x0 = at(x, tris[t][0]), x1 = at(x, tris[t][1]), x2 = at(x, tris[t][2]);
        const Vec3 N = kernels::area_normal(x0, x1, x2);
        const double nn = N.norm();
        if (!(nn > 0 && nn < std::numeric_limits<double>::infinity())) {
          P[kBad] = 1;
          continue;
        }
        n_norm[t] = nn;
        const Vec3 n = N / nn;
        n_unit[3 * t] = n[0], n_unit[3 * t + 1] = n[1], n_unit[3 * t + 2] = n[2];
        P[kArea] += 0.5 * nn;
        P[kVolume] += kernels::volume_element(x0, x1, x2);
        if (on_plaq)
          P[kPlaq] += kernels::plaquette_energy(
              Cq_per_triangle_.empty() ? Cq_ : Cq_per_triangle_[t], q, 0.5 * nn);
      }
    }
#pragma omp single
    {
      for (int c = 0; c < kChunks; ++c) {
        area += part[c][kArea];
        volume += part[c][kVolume];
        if (part[c][kBad] != 0) feasible = false;
      }
      const double kBT = units::kBT, L0 = params_.L0_nm;
      if (on_surf)
        c_surf = params_.scale_surface * params_.k_surface * kBT * (area - area_desired_) /
                 (L0 * L0 * area_desired_);
      if (on_vol)
        c_vol = params_.scale_volume * params_.k_volume * kBT * (volume - volume_desired_) /
                (L0 * L0 * L0 * volume_desired_);
    }
    if (feasible && eq15) {
      // Eq. 15 needs W = sum_h A_alpha A_beta before the hinge pass scales its gradients.
#pragma omp for schedule(static)
      for (int c = 0; c < kChunks; ++c) {
        auto [h0, h1] = chunk_range(nl, c, kChunks);
        for (int h = h0; h < h1; ++h)
          part[c][kW15] += 0.25 * n_norm[hinges[h].alpha] * n_norm[hinges[h].beta];
      }
#pragma omp single
      for (int c = 0; c < kChunks; ++c) W15 += part[c][kW15];
    }

    // Pass 2: links and hinges, each chunk scattering into its own gradient buffer.
    if (feasible) {
#pragma omp for schedule(static)
      for (int c = 0; c < kChunks; ++c) {
        double* P = part[c];
        double* g = want_grad ? s_.grad[c].data() : nullptr;
        if (g) std::fill(g, g + 3 * size_t(nv), 0.0);
        auto [l0, l1] = chunk_range(nl, c, kChunks);
        if (on_wlc) {
          const double* lmax_i = lmax_per_link_.empty() ? nullptr : lmax_per_link_.data();
          const double wlc_prefactor = kBT_over_p_ * params_.scale_wlc;  // V is linear in kBT/p
          for (int i = l0; i < l1; ++i) {
            const int a = links[i][0], b = links[i][1];
            const kernels::Wlc w{wlc_prefactor, lmax_i ? lmax_i[i] : lmax_};
            double v;
            Vec3 ga;
            if (!kernels::link(w, at(x, a), at(x, b), v, ga)) {
              P[kBad] = 1;
              break;
            }
            P[kWlc] += v;
            if (g) {
              add(g, a, ga);
              add(g, b, -ga);
            }
          }
        }
        if (on_bend) {
          const double scale15 = eq15 ? double(nl) / W15 : 1.0;  // H / W of Eq. 15
          for (int i = l0; i < l1; ++i) {
            const auto& h = hinges[i];
            const Vec3 xa = at(x, h.a), xb = at(x, h.b), xc = at(x, h.c), xd = at(x, h.d);
            const Vec3 Na = at(n_unit, h.alpha) * n_norm[h.alpha];
            const Vec3 Nb = at(n_unit, h.beta) * n_norm[h.beta];
            const kernels::HingeAngle ang = kernels::hinge_angle(xa, xb, xc, xd, Na, Nb);
            double dE;
            const double b =
                kernels::hinge_bending(k_bend_, cos_t0_, sin_t0_, ang.cos_theta, ang.sin_theta, dE);
            double weight = 1.0;
            if (eq15) {
              const double w = 0.25 * n_norm[h.alpha] * n_norm[h.beta];
              hinge_bend[i] = b;
              P[kB15] += b * w;
              weight = scale15 * w;
            } else {
              P[kBend] += b;
            }
            if (g) {
              const double s = weight * dE;
              add(g, h.a, s * ang.g_a);
              add(g, h.b, s * ang.g_b);
              add(g, h.c, s * ang.g_c);
              add(g, h.d, s * ang.g_d);
            }
          }
        }
      }
#pragma omp single
      {
        for (int c = 0; c < kChunks; ++c) {
          if (part[c][kBad] != 0) feasible = false;
          B15 += part[c][kB15];
        }
      }
    }

    // Pass 3: plaquette-area and volume gradients, one scatter per plaquette:
    // dF/dx_k = (dF/dA_alpha) dA_alpha/dx_k + (dF/dOmega) N_alpha/6.
    if (feasible && want_grad && (on_plaq || on_surf || on_vol || eq15)) {
      const double mean15 = eq15 ? B15 / W15 : 0.0, scale15 = eq15 ? double(nl) / W15 : 0.0;
#pragma omp for schedule(static)
      for (int c = 0; c < kChunks; ++c) {
        double* g = s_.grad[c].data();
        auto [t0, t1] = chunk_range(nt, c, kChunks);
        for (int t = t0; t < t1; ++t) {
          const auto& f = tris[t];
          const double A = 0.5 * n_norm[t];
          double dF_dA = c_surf;
          if (on_plaq) {
            const double C = Cq_per_triangle_.empty() ? Cq_ : Cq_per_triangle_[t];
            dF_dA -= params_.scale_plaquette * q * kernels::plaquette_energy(C, q, A) / A;
          }
          if (eq15) {
            // Eq. 15's weights w_h = A_alpha A_beta and their mean <w>: the term
            // (H/W) sum_h (b_h - B/W) grad w_h, gathered per plaquette over its three hinges.
            double sum = 0;
            for (int l : top.triangle_links()[t]) {
              const auto& h = hinges[l];
              const int other = h.alpha == t ? h.beta : h.alpha;
              sum += (hinge_bend[l] - mean15) * 0.5 * n_norm[other];
            }
            dF_dA += scale15 * sum;
          }
          const Vec3 n = at(n_unit, t);
          const Vec3 x0 = at(x, f[0]), x1 = at(x, f[1]), x2 = at(x, f[2]);
          const Vec3 gv = (c_vol * n_norm[t] / 6.0) * n;
          add(g, f[0], dF_dA * kernels::area_gradient(n, x1, x2) + gv);
          add(g, f[1], dF_dA * kernels::area_gradient(n, x2, x0) + gv);
          add(g, f[2], dF_dA * kernels::area_gradient(n, x0, x1) + gv);
        }
      }
    }

    // Reduction of the chunk buffers in fixed order, plus the dead loads.
    if (feasible && want_grad) {
      double* out = gradient->data();
#pragma omp for schedule(static)
      for (int v = 0; v < nv; ++v) {
        for (int k = 0; k < 3; ++k) {
          double s = 0;
          for (int c = 0; c < kChunks; ++c) s += s_.grad[c].data()[3 * v + k];
          out[3 * v + k] = s;
        }
      }
    }
  }

  EnergyTerms e;
  e.feasible = feasible;
  if (!feasible) return e;
  for (int c = 0; c < kChunks; ++c) {
    e.value[int(Term::wlc)] += part[c][kWlc];
    e.value[int(Term::plaquette)] += part[c][kPlaq];
    e.value[int(Term::bending)] += part[c][kBend];
  }
  e.value[int(Term::plaquette)] *= params_.scale_plaquette;
  if (eq15) e.value[int(Term::bending)] = double(nl) * B15 / W15;
  const double kBT = units::kBT, L0 = params_.L0_nm;
  if (on_surf)
    e.value[int(Term::surface)] = params_.scale_surface * params_.k_surface * kBT *
                                  (area - area_desired_) * (area - area_desired_) /
                                  (2 * L0 * L0 * area_desired_);
  if (on_vol)
    e.value[int(Term::volume)] = params_.scale_volume * params_.k_volume * kBT *
                                 (volume - volume_desired_) * (volume - volume_desired_) /
                                 (2 * L0 * L0 * L0 * volume_desired_);
  for (const auto& l : loads_) {
    e.value[int(Term::load)] -= l.force.dot(xm.col(l.vertex));
    if (want_grad) gradient->col(l.vertex) -= l.force;
  }
  if (!std::isfinite(e.total())) e.feasible = false;
  return e;
}

}  // namespace erythro::core

namespace erythro::core {

std::vector<PointLoad> tweezers_loads(const mesh::Points& x, double total_force_pN,
                                      double fraction) {
  const int n = static_cast<int>(x.cols());
  const int count = static_cast<int>(std::lround(fraction * n));
  if (!(fraction > 0 && fraction <= 0.5) || count < 1)
    throw Error("tweezers load: fraction " + std::to_string(fraction) + " of " + std::to_string(n) +
                " vertices selects no vertex");
  if (!std::isfinite(total_force_pN))
    throw Error("tweezers load: the force is not a finite number");
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  // Ties broken by index, so the choice is reproducible.
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return x(0, a) != x(0, b) ? x(0, a) < x(0, b) : a < b; });
  std::vector<PointLoad> loads;
  const double f = total_force_pN / count;
  for (int i = 0; i < count; ++i) loads.push_back({order[n - 1 - i], {f, 0, 0}});
  for (int i = 0; i < count; ++i) loads.push_back({order[i], {-f, 0, 0}});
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
  if (energy.active(Term::wlc)) {
    for (int i = 0; i < top.num_links(); ++i) {
      const auto& l = top.links()[i];
      const double L = (x.col(l[0]) - x.col(l[1])).norm();
      const double lmax = energy.link_lmax(i);
      if (!(L < lmax))
        return "link " + std::to_string(i) + " (" + std::to_string(l[0]) + "-" +
               std::to_string(l[1]) + ") has length " + std::to_string(L) +
               " nm, at or beyond Lmax = " + std::to_string(lmax) +
               " nm, where the WLC energy (Eq. 9) is infinite";
    }
  }
  return {};
}

}  // namespace erythro::core
