#include "minimizers/problem.hpp"

#include <algorithm>
#include <cmath>

namespace erythro::minimizers {

Residual residual(const Eigen::VectorXd& g) {
  Residual r;
  const int n = static_cast<int>(g.size() / 3);
  double sum = 0;
  for (int v = 0; v < n; ++v) {
    const double f2 = g.segment<3>(3 * v).squaredNorm();
    sum += f2;
    r.max = std::max(r.max, f2);
  }
  r.rms = n > 0 ? std::sqrt(sum / n) : 0.0;
  r.max = std::sqrt(r.max);
  return r;
}

double EnergyProblem::value(const Eigen::VectorXd& x, Eigen::VectorXd* gradient) const {
  const mesh::Points p = points(x);
  mesh::Points g;
  const core::EnergyTerms e = energy_.evaluate(p, gradient ? &g : nullptr);
  if (!e.feasible) return std::numeric_limits<double>::infinity();
  if (gradient) *gradient = flat(g);
  return e.total();
}

bool EnergyProblem::hessian(const Eigen::VectorXd& x, core::Hessian& H,
                            core::HessianKind kind) const {
  return energy_.hessian(points(x), H, kind);
}

std::string EnergyProblem::describe_infeasibility(const Eigen::VectorXd& x) const {
  return core::describe_infeasibility(energy_, points(x));
}

namespace {

// Smallest t > 0 with c0 + c1 t + c2 t^2 = 0, given c0 > 0 (the quadratic starts positive);
// +inf if it stays positive for all t > 0.
double first_positive_root(double c0, double c1, double c2) {
  const double inf = std::numeric_limits<double>::infinity();
  if (c2 == 0) return c1 < 0 ? -c0 / c1 : inf;
  const double disc = c1 * c1 - 4 * c2 * c0;
  if (disc < 0) return inf;  // no real root: c2 > 0, positive throughout
  const double sq = std::sqrt(disc);
  // Roots by the stable formulas: q = -(c1 + sign(c1) sq)/2, roots q/c2 and c0/q.
  const double q = -0.5 * (c1 + std::copysign(sq, c1));
  double best = inf;
  for (double r : {q / c2, q != 0 ? c0 / q : inf})
    if (r > 0 && r < best) best = r;
  return best;
}

}  // namespace

double EnergyProblem::max_step(const Eigen::VectorXd& x, const Eigen::VectorXd& d) const {
  const mesh::Topology& top = energy_.topology();
  const int nl = top.num_links(), nt = top.num_triangles();
  const bool wlc = energy_.active(core::Term::wlc);
  double t = std::numeric_limits<double>::infinity();
  if (wlc) {
#pragma omp parallel for reduction(min : t) schedule(static)
    for (int i = 0; i < nl; ++i) {
      const auto& l = top.links()[i];
      const Eigen::Vector3d e = x.segment<3>(3 * l[1]) - x.segment<3>(3 * l[0]);
      const Eigen::Vector3d de = d.segment<3>(3 * l[1]) - d.segment<3>(3 * l[0]);
      // The link law's maximum length (the WLC's contour length Lmax, a FENE's Lmax, a table's
      // last extension; per link with Reference::per_link).
      const double lmax = energy_.link_lmax(i);
      // |e + t de|^2 < Lmax^2.
      t = std::min(
          t, first_positive_root(lmax * lmax - e.squaredNorm(), -2 * e.dot(de), -de.squaredNorm()));
    }
  }
#pragma omp parallel for reduction(min : t) schedule(static)
  for (int k = 0; k < nt; ++k) {
    const auto& f = top.triangles()[k];
    const Eigen::Vector3d e1 = x.segment<3>(3 * f[1]) - x.segment<3>(3 * f[0]);
    const Eigen::Vector3d e2 = x.segment<3>(3 * f[2]) - x.segment<3>(3 * f[0]);
    const Eigen::Vector3d d1 = d.segment<3>(3 * f[1]) - d.segment<3>(3 * f[0]);
    const Eigen::Vector3d d2 = d.segment<3>(3 * f[2]) - d.segment<3>(3 * f[0]);
    // N(t) = N0 + t N1 + t^2 N2; keep N(t) . N0 > 0.
    const Eigen::Vector3d N0 = e1.cross(e2), N1 = d1.cross(e2) + e1.cross(d2), N2 = d1.cross(d2);
    t = std::min(t, first_positive_root(N0.squaredNorm(), N1.dot(N0), N2.dot(N0)));
  }
  return t;
}

}  // namespace erythro::minimizers
