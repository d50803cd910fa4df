#include "mesh/liquid.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "base/error.hpp"
#include "mesh/cell_list.hpp"

namespace erythro::mesh {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Below this many particles a step is too short to share: threads would cost more than they
// save (and spin against other processes on a busy machine).
constexpr int kParallelMin = 4096;

// Lennard-Jones 4 (s^-12 - s^-6) in s = r / sigma, and its derivative.
void lj_raw(double s, double& e, double& de) {
  const double i2 = 1 / (s * s), i6 = i2 * i2 * i2;
  e = 4 * (i6 * i6 - i6);
  de = (-48 * i6 * i6 + 24 * i6) / s;
}

// Shifted-force LJ: phi(s) - phi(sc) - (s - sc) phi'(sc) for s < sc, so that energy and force
// both vanish at the cutoff (no impulsive forces when pairs cross it, and a C1 energy for the
// quench and the lattice sums).
void lj_shifted(double s, double sc, double& e, double& de) {
  double ec, dec;
  lj_raw(sc, ec, dec);
  lj_raw(s, e, de);
  e -= ec + (s - sc) * dec;
  de -= dec;
}

// SW pair term and its derivative in s = r / sigma (zero beyond s = a).
void sw_pair(const LiquidPotential& p, double s, double& e, double& de) {
  const double d = s - p.sw_a;
  const double ex = std::exp(1 / d);
  const double sp = std::pow(s, -p.sw_p), sq = std::pow(s, -p.sw_q);
  const double poly = p.sw_B * sp - sq;
  const double dpoly = -p.sw_p * p.sw_B * sp / s + p.sw_q * sq / s;
  e = p.sw_A * poly * ex;
  de = p.sw_A * ex * (dpoly - poly / (d * d));
}

// One SW triplet about vertex i with legs u = x_j - x_i, w = x_k - x_i (nm). Adds the energy
// and the gradients with respect to x_j and x_k (that of x_i is minus their sum).
double sw_triplet(const LiquidPotential& p, const Eigen::Vector3d& u, const Eigen::Vector3d& w,
                  Eigen::Vector3d& grad_j, Eigen::Vector3d& grad_k) {
  const double ru = u.norm(), rw = w.norm();
  const double su = ru / p.sigma_nm, sw = rw / p.sigma_nm;
  const double du = su - p.sw_a, dw = sw - p.sw_a;
  const double ex = std::exp(p.sw_gamma / du + p.sw_gamma / dw);
  const double c = u.dot(w) / (ru * rw);
  const double dc = c - std::cos(p.sw_theta0_deg * kPi / 180);
  const double e = p.sw_lambda * ex * dc * dc;
  // dE/dr for each leg (through the exponential), and dE/dc.
  const double de_dru = -e * p.sw_gamma / (du * du) / p.sigma_nm;
  const double de_drw = -e * p.sw_gamma / (dw * dw) / p.sigma_nm;
  const double de_dc = 2 * p.sw_lambda * ex * dc;
  // dc/du = w / (ru rw) - c u / ru^2, and symmetrically.
  grad_j = de_dru * u / ru + de_dc * (w / (ru * rw) - c * u / (ru * ru));
  grad_k = de_drw * w / rw + de_dc * (u / (ru * rw) - c * w / (rw * rw));
  return e;
}

double pair_energy(const LiquidPotential& p, double r, double& de_dr) {
  const double s = r / p.sigma_nm;
  double e, de;
  if (p.kind == LiquidKind::lennard_jones)
    lj_shifted(s, p.lj_cutoff, e, de);
  else
    sw_pair(p, s, e, de);
  de_dr = de / p.sigma_nm;
  return e;
}

}  // namespace

// ---- the surface -----------------------------------------------------------------------------

Eq14ParticleSurface::Eq14ParticleSurface(const Eq14Surface& s) : s_(s) {
  // P must stay positive on [0, 1] for g to be a regular level set (see the header).
  for (int i = 0; i <= 100; ++i) {
    const double t = i / 100.0;
    if (!(s.c0 + s.c1 * t + s.c2 * t * t > 0))
      throw Error("Eq. 14 surface " + describe() +
                  ": c0 + c1 s + c2 s^2 must be positive on [0, 1]");
  }
  if (!(s.R > 0)) throw Error("Eq. 14 surface: R must be positive");
}

std::string Eq14ParticleSurface::describe() const {
  std::ostringstream o;
  o << "Eq. 14 (R " << s_.R << " nm, c0 " << s_.c0 << ", c1 " << s_.c1 << ", c2 " << s_.c2 << ")";
  return o.str();
}

Eigen::Vector3d Eq14ParticleSurface::project(Eigen::Vector3d& p, int&) const {
  const double R2 = s_.R * s_.R;
  Eigen::Vector3d grad;
  for (int it = 0; it < 50; ++it) {
    const double s = (p.x() * p.x() + p.z() * p.z()) / R2;
    const double P = s_.c0 + s * (s_.c1 + s * s_.c2);
    const double dP = s_.c1 + 2 * s_.c2 * s;
    const double g = p.y() * p.y() - R2 * (1 - s) * P * P;
    const double dg_ds = R2 * P * (P - 2 * (1 - s) * dP);
    grad = Eigen::Vector3d(dg_ds * 2 * p.x() / R2, 2 * p.y(), dg_ds * 2 * p.z() / R2);
    const double gg = grad.squaredNorm();
    if (!(gg > 0)) throw Error(describe() + ": the projection reached a singular point");
    const double step = g / gg;
    p -= step * grad;
    // g / |grad g| is the distance to first order: stop at 1e-9 nm.
    if (std::abs(step) * std::sqrt(gg) < 1e-9) break;
  }
  return grad.normalized();
}

std::string to_string(LiquidKind kind) {
  return kind == LiquidKind::lennard_jones ? "lennard_jones" : "stillinger_weber";
}

LiquidKind liquid_kind_from_string(const std::string& name) {
  if (name == "lj" || name == "lennard_jones") return LiquidKind::lennard_jones;
  if (name == "sw" || name == "stillinger_weber") return LiquidKind::stillinger_weber;
  throw Error("unknown liquid '" + name + "' (lennard_jones or stillinger_weber)");
}

// ---- potentials ------------------------------------------------------------------------------

double LiquidPotential::cutoff_nm() const {
  return (kind == LiquidKind::lennard_jones ? lj_cutoff : sw_a) * sigma_nm;
}

double lj_triangular_lattice_constant(double cutoff_sigma) {
  // Energy per particle of the triangular lattice of spacing a: half the sum over the lattice
  // vectors i e1 + j e2 within the cutoff. Its derivative is continuous (shifted force), so a
  // golden-section search on [1, 1.3] sigma finds the minimum.
  auto energy = [&](double a) {
    double e = 0;
    const int m = static_cast<int>(cutoff_sigma / (a * 0.8)) + 2;
    for (int i = -m; i <= m; ++i)
      for (int j = -m; j <= m; ++j) {
        if (i == 0 && j == 0) continue;
        const double x = a * (i + 0.5 * j), y = a * (std::sqrt(3.0) / 2 * j);
        const double s = std::hypot(x, y);
        if (s >= cutoff_sigma) continue;
        double ei, de;
        lj_shifted(s, cutoff_sigma, ei, de);
        e += 0.5 * ei;
      }
    return e;
  };
  double lo = 1.0, hi = 1.3;
  const double g = (std::sqrt(5.0) - 1) / 2;
  double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
  double fa = energy(a), fb = energy(b);
  while (hi - lo > 1e-12) {
    if (fa < fb) {
      hi = b, b = a, fb = fa, a = hi - g * (hi - lo), fa = energy(a);
    } else {
      lo = a, a = b, fa = fb, b = lo + g * (hi - lo), fb = energy(b);
    }
  }
  return 0.5 * (lo + hi);
}

LiquidPotential LiquidPotential::lennard_jones(double lattice_constant_nm, double cutoff_sigma) {
  if (!(lattice_constant_nm > 0))
    throw Error("Lennard-Jones liquid: the lattice constant must be positive");
  if (!(cutoff_sigma > 1.5)) throw Error("Lennard-Jones liquid: the cutoff must exceed 1.5 sigma");
  LiquidPotential p;
  p.kind = LiquidKind::lennard_jones;
  p.lj_cutoff = cutoff_sigma;
  p.sigma_nm = lattice_constant_nm / lj_triangular_lattice_constant(cutoff_sigma);
  return p;
}

double liquid_energy_reference(const LiquidPotential& p, const Points& x, Points* forces) {
  const int n = static_cast<int>(x.cols());
  const double rc = p.cutoff_nm();
  Points grad = Points::Zero(3, n);
  double e = 0;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const Eigen::Vector3d d = x.col(j) - x.col(i);
      const double r = d.norm();
      if (r >= rc) continue;
      double de;
      e += pair_energy(p, r, de);
      grad.col(j) += de * d / r;
      grad.col(i) -= de * d / r;
    }
  if (p.kind == LiquidKind::stillinger_weber)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        if (j == i || (x.col(j) - x.col(i)).norm() >= rc) continue;
        for (int k = j + 1; k < n; ++k) {
          if (k == i || (x.col(k) - x.col(i)).norm() >= rc) continue;
          Eigen::Vector3d gj, gk;
          e += sw_triplet(p, x.col(j) - x.col(i), x.col(k) - x.col(i), gj, gk);
          grad.col(j) += gj;
          grad.col(k) += gk;
          grad.col(i) -= gj + gk;
        }
      }
  if (forces) *forces = -grad;
  return e;
}

// ---- dynamics --------------------------------------------------------------------------------

Liquid::Liquid(Points x, const LiquidPotential& potential, uint64_t seed)
    : potential_(potential), x_(std::move(x)), rng_(seed) {
  if (x_.cols() < 4) throw Error("liquid: needs at least 4 particles");
  if (!x_.allFinite()) throw Error("liquid: particle positions are not finite");
  if (!(potential_.sigma_nm > 0)) throw Error("liquid: sigma must be positive");
  // A skin of 0.3 sigma: lists of about twice the pairs within the cutoff, rebuilt every ~20
  // steps in the liquid.
  skin_nm_ = 0.3 * potential_.sigma_nm;
  v_ = Points::Zero(3, x_.cols());
  normals_.assign(x_.cols(), Eigen::Vector3d::Zero());
  hints_.assign(x_.cols(), -1);
}

void Liquid::build_neighbours() {
  const int n = size();
  const CellList cells(x_, potential_.cutoff_nm() + skin_nm_);
  std::vector<int> count(n + 1, 0);
  std::vector<Link> pairs = cells.pairs(x_);
  for (const Link& l : pairs) ++count[l[0] + 1], ++count[l[1] + 1];
  start_.assign(n + 1, 0);
  for (int i = 0; i < n; ++i) start_[i + 1] = start_[i] + count[i + 1];
  neighbours_.resize(start_[n]);
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (const Link& l : pairs) {
    neighbours_[fill[l[0]]++] = l[1];
    neighbours_[fill[l[1]]++] = l[0];
  }
  x_at_build_ = x_;
  ++builds_;
}

void Liquid::ensure_neighbours() {
  if (x_at_build_.cols() != x_.cols()) return build_neighbours();
  const double max2 = (x_ - x_at_build_).colwise().squaredNorm().maxCoeff();
  if (4 * max2 > skin_nm_ * skin_nm_) build_neighbours();
}

void Liquid::compute_forces() {
  ensure_neighbours();
  const LiquidPotential& p = potential_;
  const int n = size();
  const double rc = p.cutoff_nm(), rc2 = rc * rc;
  const bool sw = p.kind == LiquidKind::stillinger_weber;
  // The shifted LJ's constants, once: phi(sc) and phi'(sc).
  double lj_ec = 0, lj_dec = 0;
  if (!sw) lj_raw(p.lj_cutoff, lj_ec, lj_dec);
  const double inv_sigma = 1 / p.sigma_nm;
  const double cos_theta0 = std::cos(p.sw_theta0_deg * kPi / 180);
  // The particles are split into a fixed number of chunks, each accumulating into its own force
  // buffer, summed in chunk order: the forces (and so the trajectory from a seed) are the same
  // bit for bit whatever the number of threads.
  constexpr int kChunks = 8;
  if (static_cast<int>(chunk_f_.size()) != kChunks) chunk_f_.resize(kChunks);
  double chunk_e[kChunks] = {};
#pragma omp parallel for schedule(static, 1) if (n >= kParallelMin)
  for (int c = 0; c < kChunks; ++c) {
    Points& fc = chunk_f_[c];
    fc.setZero(3, n);
    double e = 0;
    std::vector<int> legs;
    std::vector<Eigen::Vector3d> leg_u;
    std::vector<double> leg_r, leg_E, leg_g;
    const int lo = static_cast<int>(static_cast<long>(n) * c / kChunks);
    const int hi = static_cast<int>(static_cast<long>(n) * (c + 1) / kChunks);
    for (int i = lo; i < hi; ++i) {
      legs.clear();
      const Eigen::Vector3d xi = x_.col(i);
      for (int s = start_[i]; s < start_[i + 1]; ++s) {
        const int j = neighbours_[s];
        if (!sw && j < i) continue;  // LJ: each pair once, from its lower vertex
        const Eigen::Vector3d d = x_.col(j) - xi;
        const double r2 = d.squaredNorm();
        if (r2 >= rc2) continue;
        if (sw) legs.push_back(j);
        if (j < i) continue;
        const double r = std::sqrt(r2);
        double pe, de;
        if (sw) {
          sw_pair(p, r * inv_sigma, pe, de);
        } else {
          lj_raw(r * inv_sigma, pe, de);
          pe -= lj_ec + (r * inv_sigma - p.lj_cutoff) * lj_dec;
          de -= lj_dec;
        }
        e += pe;
        const Eigen::Vector3d g = (de * inv_sigma / r) * d;
        fc.col(j) -= g;
        fc.col(i) += g;
      }
      if (!sw || legs.size() < 2) continue;
      // The SW triplets about i (sw_triplet's formulas, the per-leg factors computed once):
      // e = lambda E_a E_b (c - c0)^2 with E_l = exp(gamma / (r_l/sigma - a)), c = u_a . u_b.
      leg_u.resize(legs.size());
      leg_r.resize(legs.size());
      leg_E.resize(legs.size());
      leg_g.resize(legs.size());
      for (std::size_t a = 0; a < legs.size(); ++a) {
        const Eigen::Vector3d d = x_.col(legs[a]) - xi;
        leg_r[a] = d.norm();
        leg_u[a] = d / leg_r[a];
        const double dl = leg_r[a] * inv_sigma - p.sw_a;
        leg_E[a] = std::exp(p.sw_gamma / dl);
        leg_g[a] = -p.sw_gamma / (dl * dl) * inv_sigma;  // d ln E_l / d r_l
      }
      for (std::size_t a = 0; a < legs.size(); ++a)
        for (std::size_t b = a + 1; b < legs.size(); ++b) {
          const double c = leg_u[a].dot(leg_u[b]);
          const double dc = c - cos_theta0;
          const double lee = p.sw_lambda * leg_E[a] * leg_E[b];
          const double et = lee * dc * dc;
          const double de_dc = 2 * lee * dc;
          e += et;
          const Eigen::Vector3d gj =
              (et * leg_g[a]) * leg_u[a] + (de_dc / leg_r[a]) * (leg_u[b] - c * leg_u[a]);
          const Eigen::Vector3d gk =
              (et * leg_g[b]) * leg_u[b] + (de_dc / leg_r[b]) * (leg_u[a] - c * leg_u[b]);
          fc.col(legs[a]) -= gj;
          fc.col(legs[b]) -= gk;
          fc.col(i) += gj + gk;
        }
    }
    chunk_e[c] = e;
  }
  f_ = chunk_f_[0];
  double e = chunk_e[0];
  for (int c = 1; c < kChunks; ++c) {
    f_ += chunk_f_[c];
    e += chunk_e[c];
  }
  if (!std::isfinite(e))
    throw Error("liquid: the energy is not finite (particles on top of each other?)");
  energy_ = e;
  // Only the tangential part acts: the normal part is taken by the constraint.
  for (int i = 0; i < n; ++i) f_.col(i) -= f_.col(i).dot(normals_[i]) * normals_[i];
}

void Liquid::place_on(const ParticleSurface& surface, double kT) {
  std::normal_distribution<double> gauss;
  // Mass 1 in units where sigma = 1: m = 1 / sigma_nm^2 with positions in nm (see the header),
  // so the thermal velocity spread per component is sqrt(kT / m) = sigma_nm sqrt(kT).
  const double spread = potential_.sigma_nm * std::sqrt(std::max(kT, 0.0));
  for (int i = 0; i < size(); ++i) {
    Eigen::Vector3d p = x_.col(i);
    hints_[i] = -1;  // a new surface
    normals_[i] = surface.project(p, hints_[i]);
    x_.col(i) = p;
    Eigen::Vector3d v(gauss(rng_), gauss(rng_), gauss(rng_));
    v *= spread;
    v_.col(i) = v - v.dot(normals_[i]) * normals_[i];
  }
  compute_forces();
}

void Liquid::drift(const ParticleSurface& surface, double dt) {
  // An exception must not leave an OpenMP region: the first one is kept and rethrown after.
  std::string failure;
#pragma omp parallel for schedule(static) if (size() >= kParallelMin)
  for (int i = 0; i < size(); ++i) {
    Eigen::Vector3d p = x_.col(i) + dt * v_.col(i);
    try {
      if (!p.allFinite())
        throw Error("particle " + std::to_string(i) + " left to a non-finite position (velocity " +
                    std::to_string(v_.col(i).norm()) + ", force " +
                    std::to_string(f_.col(i).norm()) + ")");
      normals_[i] = surface.project(p, hints_[i]);
    } catch (const std::exception& e) {
#pragma omp critical(liquid_drift_failure)
      if (failure.empty()) failure = e.what();
      continue;
    }
    // The velocity that the constrained move implies, then its tangential part.
    Eigen::Vector3d v = (p - x_.col(i)) / dt;
    x_.col(i) = p;
    v_.col(i) = v - v.dot(normals_[i]) * normals_[i];
  }
  if (!failure.empty())
    throw Error("liquid: " + failure + " (the dynamics blew up; lower the time step)");
}

void Liquid::step(const ParticleSurface& surface, const LangevinSettings& s) {
  const double inv_m = potential_.sigma_nm * potential_.sigma_nm;
  v_ += 0.5 * s.dt * inv_m * f_;
  drift(surface, 0.5 * s.dt);
  const double c1 = std::exp(-s.friction * s.dt);
  const double c2 = potential_.sigma_nm * std::sqrt(std::max(s.kT, 0.0) * (1 - c1 * c1));
  std::normal_distribution<double> gauss;
  for (int i = 0; i < size(); ++i) {
    Eigen::Vector3d xi(gauss(rng_), gauss(rng_), gauss(rng_));
    xi -= xi.dot(normals_[i]) * normals_[i];
    v_.col(i) = c1 * v_.col(i) + c2 * xi;
  }
  drift(surface, 0.5 * s.dt);
  compute_forces();
  v_ += 0.5 * s.dt * inv_m * f_;
  for (int i = 0; i < size(); ++i) v_.col(i) -= v_.col(i).dot(normals_[i]) * normals_[i];
  if (!v_.allFinite()) throw Error("liquid: the dynamics blew up (time step too large?)");
}

double Liquid::temperature() const {
  // Kinetic energy sum m v^2 / 2 with m = 1 / sigma^2, over 2 tangential degrees of freedom each.
  const double m = 1 / (potential_.sigma_nm * potential_.sigma_nm);
  return m * v_.squaredNorm() / (2.0 * size());
}

double Liquid::max_force() const {
  return std::sqrt(f_.colwise().squaredNorm().maxCoeff()) * potential_.sigma_nm;
}

QuenchReport Liquid::quench(const ParticleSurface& surface, const QuenchSettings& q) {
  // FIRE: MD with the velocity mixed toward the force direction while the power F.v stays
  // positive; stopped and slowed down when it turns negative.
  const double inv_m = potential_.sigma_nm * potential_.sigma_nm;
  const double alpha0 = 0.1, f_alpha = 0.99, f_inc = 1.1, f_dec = 0.5;
  const int n_min = 5;
  // A floor for the step: repeated halvings must not reach 0 (the drift divides by dt).
  constexpr double kMinDt = 0.02;
  double dt = q.dt, alpha = alpha0;
  int positive = 0;
  v_.setZero();
  for (int i = 0; i < size(); ++i) {
    Eigen::Vector3d p = x_.col(i);
    normals_[i] = surface.project(p, hints_[i]);
    x_.col(i) = p;
  }
  compute_forces();
  QuenchReport report;
  double e_block = energy_;
  for (long it = 0; it < q.max_steps; ++it) {
    report.steps = it;
    if (max_force() < q.force_tolerance) {
      report.converged = true;
      break;
    }
    if (it % 1000 == 0) {
      if (it > 0 && std::abs(energy_ - e_block) <= q.energy_tolerance * std::abs(energy_)) {
        report.converged = report.by_energy = true;
        break;
      }
      e_block = energy_;
    }
    if (q.progress && it > 0 && it % q.progress_every == 0) {
      report.max_force = max_force();
      report.energy = energy_;
      q.progress(report);
    }
    const double power = (f_.array() * v_.array()).sum();
    if (power > 0) {
      const double vn = v_.norm(), fn = f_.norm();
      if (fn > 0) v_ = (1 - alpha) * v_ + alpha * vn / fn * f_;
      if (++positive > n_min) {
        dt = std::min(dt * f_inc, q.dt_max);
        alpha *= f_alpha;
      }
    } else {
      v_.setZero();
      dt = std::max(dt * f_dec, kMinDt * q.dt);
      alpha = alpha0;
      positive = 0;
    }
    v_ += dt * inv_m * f_;
    // No particle moves more than 0.1 sigma in a step (ASE's "maxmove"): on a triangulated
    // shape a long step can carry a particle over a ridge, and the projection back is not part
    // of the energy that FIRE watches.
    const double max_move = 0.1 * potential_.sigma_nm;
    for (int i = 0; i < size(); ++i) {
      const double move = dt * v_.col(i).norm();
      if (move > max_move) v_.col(i) *= max_move / move;
    }
    const double e_before = energy_;
    drift(surface, dt);
    compute_forces();
    // An uphill step (the projections, or a too long step) counts as a negative power.
    if (energy_ > e_before + 1e-10 * std::abs(e_before)) {
      v_.setZero();
      dt = std::max(dt * f_dec, kMinDt * q.dt);
      alpha = alpha0;
      positive = 0;
    }
  }
  report.max_force = max_force();
  report.energy = energy_;
  v_.setZero();
  return report;
}

}  // namespace erythro::mesh
