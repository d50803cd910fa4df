// Network generators (paper, "Network generation"): the icosahedron network (Scheme 1), the
// random decimation that jump-starts the liquefied network (40,962 -> 28,673 vertices), and the
// analytic surfaces of Eq. 14. The CGAL triangulation lives in delaunay.cpp.
#include "mesh/generators.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <unordered_map>
#include <vector>

#include "base/format.hpp"

namespace erythro::mesh {
namespace {

constexpr double kPi = std::numbers::pi;

// ---------------------------------------------------------------------------------------------
// Icosahedron subdivision

uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (uint64_t(uint32_t(a)) << 32) | uint32_t(b);
}

// ---------------------------------------------------------------------------------------------
// Gauss-Legendre quadrature for the Eq. 14 integrals.

struct GaussRule {
  std::vector<double> node, weight;  // on [-1, 1]
};

// Nodes by Newton's method on P_n from the Chebyshev-like initial guesses (Numerical Recipes
// "gauleg"); accurate to rounding for moderate n.
GaussRule gauss_legendre(int n) {
  GaussRule g;
  g.node.resize(n);
  g.weight.resize(n);
  for (int i = 0; i < (n + 1) / 2; ++i) {
    double z = std::cos(kPi * (i + 0.75) / (n + 0.5)), dp = 0;
    for (int it = 0; it < 100; ++it) {
      double p1 = 1, p2 = 0;
      for (int j = 1; j <= n; ++j) {
        const double p3 = p2;
        p2 = p1;
        p1 = ((2.0 * j - 1) * z * p2 - (j - 1.0) * p3) / j;
      }
      dp = n * (z * p1 - p2) / (z * z - 1);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    g.node[i] = -z;
    g.node[n - 1 - i] = z;
    g.weight[i] = g.weight[n - 1 - i] = 2 / ((1 - z * z) * dp * dp);
  }
  return g;
}

// Composite Gauss-Legendre on [a, b], doubling the panel count until two successive estimates
// agree to ~1e-14 relative. The Eq. 14 integrands are analytic in the angle variable, so this
// converges after very few doublings.
template <class F>
double integrate(F f, double a, double b) {
  static const GaussRule rule = gauss_legendre(20);
  auto composite = [&](int panels) {
    const double h = (b - a) / panels;
    double sum = 0;
    for (int p = 0; p < panels; ++p) {
      const double mid = a + (p + 0.5) * h;
      for (size_t k = 0; k < rule.node.size(); ++k)
        sum += rule.weight[k] * f(mid + 0.5 * h * rule.node[k]);
    }
    return 0.5 * h * sum;
  };
  double prev = composite(1);
  for (int panels = 2; panels <= (1 << 16); panels *= 2) {
    const double cur = composite(panels);
    if (std::abs(cur - prev) <= 1e-14 * std::abs(cur)) return cur;
    prev = cur;
  }
  throw Error("Eq. 14 quadrature did not converge (is the surface self-intersecting?)");
}

// ---------------------------------------------------------------------------------------------
// Portable random choice. std::uniform_int_distribution's output is implementation-defined, so
// the same seed would give different networks with libstdc++ and libc++; the raw output of
// std::mt19937_64 is fixed by the standard.

// Uniform integer in [0, m), m >= 1: rejection of the low 2^64 mod m raw values makes the
// modulo unbiased.
uint64_t uniform_below(std::mt19937_64& engine, uint64_t m) {
  const uint64_t threshold = (0 - m) % m;  // = 2^64 mod m
  for (;;) {
    const uint64_t r = engine();
    if (r >= threshold) return r % m;
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------

Surface icosphere(int level, double radius) {
  if (level < 0 || level > 9)
    throw Error("icosphere level " + std::to_string(level) +
                " out of range [0, 9] (level L has 10*4^L+2 vertices; level 6 is the paper's "
                "40,962-vertex network)");
  if (!(radius > 0) || !std::isfinite(radius))
    throw Error("icosphere radius " + format_number(radius, 17) +
                " nm must be positive and finite");

  // Regular icosahedron: cyclic permutations of (0, +-1, +-phi).
  const double phi = (1 + std::sqrt(5.0)) / 2;
  std::vector<Eigen::Vector3d> v = {{-1, phi, 0}, {1, phi, 0}, {-1, -phi, 0}, {1, -phi, 0},
                                    {0, -1, phi}, {0, 1, phi}, {0, -1, -phi}, {0, 1, -phi},
                                    {phi, 0, -1}, {phi, 0, 1}, {-phi, 0, -1}, {-phi, 0, 1}};
  for (auto& p : v) p.normalize();
  std::vector<Triangle> tris = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  // Enforce outward CCW from geometry rather than trusting the table: every face of the convex
  // icosahedron has the origin strictly on its inner side, so the sign of det is unambiguous.
  for (auto& f : tris)
    if (v[f[0]].dot(v[f[1]].cross(v[f[2]])) < 0) std::swap(f[1], f[2]);

  // Each level splits every triangle into four through its edge midpoints, pushed onto the unit
  // sphere at once (so later levels subdivide spherical, not flat, triangles: more uniform
  // links). One midpoint per edge, shared by both triangles (edge -> vertex map).
  const size_t final_vertices = 10 * (size_t(1) << (2 * level)) + 2;
  v.reserve(final_vertices);
  std::unordered_map<uint64_t, int> midpoint;
  for (int l = 0; l < level; ++l) {
    midpoint.clear();
    midpoint.reserve(tris.size() * 3 / 2 * 2);
    auto mid = [&](int a, int b) {
      auto [it, inserted] = midpoint.try_emplace(edge_key(a, b), static_cast<int>(v.size()));
      if (inserted) v.push_back((v[a] + v[b]).normalized());
      return it->second;
    };
    std::vector<Triangle> next;
    next.reserve(4 * tris.size());
    for (const auto& f : tris) {
      const int ab = mid(f[0], f[1]), bc = mid(f[1], f[2]), ca = mid(f[2], f[0]);
      next.push_back({f[0], ab, ca});
      next.push_back({f[1], bc, ab});
      next.push_back({f[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    tris = std::move(next);
  }

  Points x(3, static_cast<Eigen::Index>(v.size()));
  for (size_t i = 0; i < v.size(); ++i) x.col(i) = radius * v[i].normalized();
  return make_surface(std::move(x), std::move(tris), "icosphere level " + std::to_string(level));
}

// ---------------------------------------------------------------------------------------------
// Eq. 14

Eq14Surface Eq14Surface::sphere() {
  return {3270.0, 1.0, 0.0, 0.0};
}

Eq14Surface Eq14Surface::biconcave() {
  return {3910.0, 0.1035805, 1.001279, -0.561381};
}

Eq14Surface Eq14Surface::morph(double t) {
  if (!(t >= 0 && t <= 1))
    throw Error("Eq. 14 morph parameter t = " + format_number(t, 17) +
                " out of range [0, 1] (0: sphere, 1: biconcave)");
  // (1-t) a + t b rather than a + t (b-a): exact at both ends.
  const Eq14Surface a = sphere(), b = biconcave();
  auto lerp = [t](double p, double q) { return (1 - t) * p + t * q; };
  return {lerp(a.R, b.R), lerp(a.c0, b.c0), lerp(a.c1, b.c1), lerp(a.c2, b.c2)};
}

double Eq14Surface::half_thickness(double r) const {
  if (!(r >= 0 && r <= R * (1 + 1e-12)))
    throw Error("Eq. 14 half_thickness: r = " + format_number(r, 17) +
                " nm outside [0, R = " + format_number(R, 17) + " nm]");
  const double rho2 = std::min(1.0, (r / R) * (r / R));
  return R * std::sqrt(1 - rho2) * (c0 + c1 * rho2 + c2 * rho2 * rho2);
}

Eigen::Vector3d Eq14Surface::project_radially(const Eigen::Vector3d& p) const {
  const double n = p.norm();
  if (!std::isfinite(n))
    throw Error("Eq. 14 projection: point (" + format_number(p.x(), 17) + ", " +
                format_number(p.y(), 17) + ", " + format_number(p.z(), 17) + ") is not finite");
  if (!(n > 0)) throw Error("Eq. 14 projection: the origin has no radial direction");
  const Eigen::Vector3d u = p / n;
  const double a = std::hypot(u.x(), u.z());  // radial (in-plane) component of the direction
  const double b = std::abs(u.y());           // axial component

  // Parametrize the upper half of the meridian by phi in [0, pi/2]: r = R sin(phi),
  // y = R cos(phi) P(sin^2 phi), P(s) = c0 + c1 s + c2 s^2 (Eq. 14 with rho = sin(phi)). This
  // removes the sqrt singularity at the rim (phi = pi/2), so the ray condition
  //   F(phi) = b r(phi) - a y(phi) = 0   (the point (r, y) lies on the ray's meridian line)
  // is smooth and Newton converges quadratically everywhere. F(0) = -a R c0 <= 0 and
  // F(pi/2) = b R >= 0; star-shapedness about the origin makes the root unique.
  auto P = [&](double s) { return c0 + s * (c1 + s * c2); };
  auto dP = [&](double s) { return c1 + 2 * s * c2; };
  auto F = [&](double ph) {
    const double s = std::sin(ph), c = std::cos(ph);
    return R * (b * s - a * c * P(s * s));
  };
  auto dF = [&](double ph) {
    const double s = std::sin(ph), c = std::cos(ph);
    return R * (b * c + a * s * P(s * s) - a * c * dP(s * s) * 2 * s * c);
  };

  double lo = 0, hi = kPi / 2, ph;
  const double flo = F(lo), fhi = F(hi);
  if (flo >= 0) {
    ph = lo;  // on the axis (a = 0): the pole
  } else if (fhi <= 0) {
    ph = hi;  // in the equatorial plane (b = 0): the rim
  } else {
    // Safeguarded Newton (Numerical Recipes' rtsafe): keep the sign-change bracket [lo, hi];
    // bisect whenever the Newton step would leave it or is not shrinking fast enough.
    ph = 0.5 * (lo + hi);
    double dx = hi - lo, dx_old = dx;
    for (int it = 0; it < 200; ++it) {
      const double f = F(ph);
      if (f == 0) break;
      (f < 0 ? lo : hi) = ph;
      const double d = dF(ph);
      const double newton = ph - f / d;
      dx_old = dx;
      if (!(newton > lo && newton < hi) || std::abs(2 * f) > std::abs(dx_old * d)) {
        dx = 0.5 * (hi - lo);
        ph = lo + dx;
      } else {
        dx = ph - newton;
        ph = newton;
      }
      if (std::abs(dx) <= 1e-17 + std::numeric_limits<double>::epsilon() * ph) break;
    }
  }
  const double s = std::sin(ph), c = std::cos(ph);
  const double r = R * s, y = R * c * P(s * s);
  return std::hypot(r, y) * u;
}

Eigen::Vector2d Eq14Surface::meridian(double u) const {
  const double s = std::sin(u), s2 = s * s;
  return {R * s, R * std::cos(u) * (c0 + s2 * (c1 + s2 * c2))};
}

double Eq14Surface::distance(const Eigen::Vector3d& p) const {
  // Nearest point of the meridian in the half-plane of p: coarse scan, then golden section.
  const Eigen::Vector2d q(std::hypot(p.x(), p.z()), p.y());
  auto d2 = [&](double u) { return (meridian(u) - q).squaredNorm(); };
  const int n = 720;
  int best = 0;
  for (int i = 1; i <= n; ++i)
    if (d2(kPi * i / n) < d2(kPi * best / n)) best = i;
  double a = kPi * std::max(best - 1, 0) / n, b = kPi * std::min(best + 1, n) / n;
  const double phi = 0.5 * (std::sqrt(5.0) - 1);
  double c = b - phi * (b - a), d = a + phi * (b - a);
  for (int it = 0; it < 60; ++it) {
    if (d2(c) < d2(d))
      b = d;
    else
      a = c;
    c = b - phi * (b - a);
    d = a + phi * (b - a);
  }
  return std::sqrt(d2(0.5 * (a + b)));
}

Surface map_equal_area(const Surface& sphere, const Eq14Surface& surface) {
  // Cumulative area along the meridian, tabulated in u (trapezoid rule on a fine grid).
  const int n = 20000;
  std::vector<double> cum(n + 1, 0.0);
  for (int i = 1; i <= n; ++i) {
    const Eigen::Vector2d a = surface.meridian(kPi * (i - 1) / n),
                          b = surface.meridian(kPi * i / n);
    cum[i] = cum[i - 1] + kPi * (a.x() + b.x()) * (b - a).norm();  // 2 pi r ds
  }
  Surface out = sphere;
  for (int v = 0; v < sphere.x.cols(); ++v) {
    const Eigen::Vector3d p = sphere.x.col(v);
    const double len = p.norm();
    if (!(len > 0))
      throw Error("equal-area map: vertex " + std::to_string(v) + " is at the origin");
    const double frac = 0.5 * (1.0 - std::clamp(p.y() / len, -1.0, 1.0));
    const double target = frac * cum[n];
    const int i =
        std::clamp(int(std::upper_bound(cum.begin(), cum.end(), target) - cum.begin()), 1, n);
    const double w = cum[i] > cum[i - 1] ? (target - cum[i - 1]) / (cum[i] - cum[i - 1]) : 0.0;
    const Eigen::Vector2d m = surface.meridian(kPi * (i - 1 + w) / n);
    const double phi = std::atan2(p.z(), p.x());
    out.x.col(v) = Eigen::Vector3d(m.x() * std::cos(phi), m.y(), m.x() * std::sin(phi));
  }
  validate_geometry(out.topology, out.x, "equal-area map");
  return out;
}

double Eq14Surface::area() const {
  // Surface of revolution about y, both halves: A = 2 * int 2 pi r |dC/dphi| dphi with the
  // meridian C(phi) = (R sin phi, R cos phi P(sin^2 phi)); smooth in phi (see project_radially).
  auto f = [&](double ph) {
    const double s = std::sin(ph), c = std::cos(ph), s2 = s * s;
    const double dr = R * c;
    const double dy = R * (-s * (c0 + s2 * (c1 + s2 * c2)) + c * (c1 + 2 * s2 * c2) * 2 * s * c);
    return 2 * kPi * R * s * std::hypot(dr, dy);
  };
  return 2 * integrate(f, 0, kPi / 2);
}

double Eq14Surface::volume() const {
  // V = 2 * int_0^R 2 pi r y(r) dr, with r = R sin(phi), dr = R cos(phi) dphi.
  auto f = [&](double ph) {
    const double s = std::sin(ph), c = std::cos(ph), s2 = s * s;
    const double y = R * c * (c0 + s2 * (c1 + s2 * c2));
    return 2 * kPi * R * s * y * R * c;
  };
  return 2 * integrate(f, 0, kPi / 2);
}

// ---------------------------------------------------------------------------------------------

Surface project_onto(const Surface& s, const Eq14Surface& surface) {
  Surface out;
  out.topology = s.topology;
  out.x.resize(3, s.x.cols());
  for (Eigen::Index v = 0; v < s.x.cols(); ++v) out.x.col(v) = surface.project_radially(s.x.col(v));
  validate_geometry(out.topology, out.x, "projection onto Eq. 14 surface");
  return out;
}

Surface decimate(const Surface& s, int count, uint64_t seed) {
  const int n = static_cast<int>(s.x.cols());
  if (count < 0)
    throw Error("decimate: cannot delete a negative number of vertices (" + std::to_string(count) +
                ")");
  if (n - count < 4)
    throw Error("decimate: deleting " + std::to_string(count) + " of " + std::to_string(n) +
                " vertices would leave " + std::to_string(n - count) +
                "; a closed surface needs at least 4");

  // Partial Fisher-Yates: the first `count` entries become a uniform random subset.
  std::mt19937_64 engine(seed);
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  for (int i = 0; i < count; ++i) {
    const int j = i + static_cast<int>(uniform_below(engine, uint64_t(n - i)));
    std::swap(order[i], order[j]);
  }
  std::vector<char> removed(n, 0);
  for (int i = 0; i < count; ++i) removed[order[i]] = 1;

  Points kept(3, n - count);
  int k = 0;
  for (int v = 0; v < n; ++v)
    if (!removed[v]) kept.col(k++) = s.x.col(v);
  return triangulate_star_shaped(kept, "decimation (seed " + std::to_string(seed) + ", " +
                                           std::to_string(count) + " of " + std::to_string(n) +
                                           " vertices deleted)");
}

}  // namespace erythro::mesh
