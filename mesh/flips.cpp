#include "mesh/flips.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace erythro::mesh {
namespace {

// A violation must exceed this, relative to the quantity's natural scale, to count: exactly
// cocircular quads (both diagonals equally Delaunay) would otherwise flip on round-off alone.
constexpr double kRelTol = 1e-12;
constexpr double kPi = std::numbers::pi;

// Is edge ab (triangles abc and bad, counter-clockwise) non-Delaunay? `p` holds the positions
// for `angles` and the unit directions for `projected_sphere`.
template <FlipCriterion C>
bool violates(const Points& p, int a, int b, int c, int d) {
  const Eigen::Vector3d pa = p.col(a), pb = p.col(b), pc = p.col(c), pd = p.col(d);
  if constexpr (C == FlipCriterion::angles) {
    // With alpha at c and beta at d, both in [0, pi]: alpha + beta > pi exactly when
    // sin(alpha + beta) < 0, and |u1||v1||u2||v2| sin(alpha + beta) = |u1 x v1| (u2 . v2) +
    // (u1 . v1) |u2 x v2| (the cotangent-weight sign), free of the two atan2 calls. Where it
    // is within round-off of 0 (alpha + beta near pi, or both triangles degenerate: near 0 or
    // 2 pi) the angles themselves decide, with a relative tolerance.
    const Eigen::Vector3d u1 = pa - pc, v1 = pb - pc, u2 = pa - pd, v2 = pb - pd;
    const double s1 = u1.cross(v1).norm(), c1 = u1.dot(v1);
    const double s2 = u2.cross(v2).norm(), c2 = u2.dot(v2);
    const double e = s1 * c2 + c1 * s2;
    const double scale =
        std::sqrt(u1.squaredNorm() * v1.squaredNorm() * u2.squaredNorm() * v2.squaredNorm());
    if (std::abs(e) > 1e-9 * scale) return e < 0;
    return std::atan2(s1, c1) + std::atan2(s2, c2) > kPi * (1 + kRelTol);
  } else {
    // d beyond the plane of abc (on the side of its outward normal) means d's direction is
    // inside the spherical circumcircle of abc; the scale is the product of the three lengths.
    const Eigen::Vector3d ab = pb - pa, ac = pc - pa, ad = pd - pa;
    const double det = ab.cross(ac).dot(ad);
    return det > 0 &&
           det * det > kRelTol * kRelTol * ab.squaredNorm() * ac.squaredNorm() * ad.squaredNorm();
  }
}

// Unit directions of the positions: the points the projected_sphere criterion works on.
Points directions(const Points& x) {
  Points u = x;
  for (Eigen::Index i = 0; i < u.cols(); ++i) {
    const double r = u.col(i).norm();
    if (!(r > 0))
      throw Error("FlipMesh: vertex " + std::to_string(i) +
                  " is at the origin: it has no direction for the projected_sphere criterion");
    u.col(i) /= r;
  }
  return u;
}

}  // namespace

FlipMesh::FlipMesh(const Topology& topology)
    : origin_(3 * topology.num_triangles()),
      twin_(3 * topology.num_triangles()),
      vertex_halfedge_(topology.num_vertices(), -1),
      degree_(topology.degree()) {
  // Pair half-edges through the Topology's link numbering: half-edge 3t+k runs
  // triangles()[t][k] -> [k+1], the link opposite vertex k+2, triangle_links()[t][(k+2)%3].
  std::vector<int> first(topology.num_links(), -1);
  const auto& tris = topology.triangles();
  const auto& tl = topology.triangle_links();
  for (int t = 0; t < topology.num_triangles(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int h = 3 * t + k;
      origin_[h] = tris[t][k];
      vertex_halfedge_[tris[t][k]] = h;
      const int link = tl[t][(k + 2) % 3];
      if (first[link] < 0) {
        first[link] = h;
      } else {
        twin_[h] = first[link];
        twin_[first[link]] = h;
      }
    }
}

std::vector<Triangle> FlipMesh::triangles() const {
  std::vector<Triangle> t(num_triangles());
  for (int f = 0; f < num_triangles(); ++f)
    t[f] = {origin_[3 * f], origin_[3 * f + 1], origin_[3 * f + 2]};
  return t;
}

Topology FlipMesh::topology(const std::string& source) const {
  return Topology::from_triangles(num_vertices(), triangles(), source);
}

bool FlipMesh::has_edge(int u, int v) const {
  if (degree_[v] < degree_[u]) std::swap(u, v);  // walk the smaller fan
  // Outgoing half-edges of u in turn: twin(prev(h)) leaves u through the next link of its fan.
  const int h0 = vertex_halfedge_[u];
  int h = h0;
  do {
    if (origin_[next(h)] == v) return true;
    h = twin_[prev(h)];
  } while (h != h0);
  return false;
}

void FlipMesh::check_points(const Points& x, const char* what) const {
  if (x.cols() != num_vertices())
    throw Error(std::string("FlipMesh::") + what + ": " + std::to_string(x.cols()) +
                " positions for a mesh of " + std::to_string(num_vertices()) + " vertices");
  for (Eigen::Index i = 0; i < x.cols(); ++i)
    if (!x.col(i).allFinite())
      throw Error(std::string("FlipMesh::") + what + ": vertex " + std::to_string(i) +
                  " has a non-finite position");
}

// The flip loop, instantiated per criterion so that the predicate inlines into the hot loop.
template <FlipCriterion C>
int FlipMesh::lawson(const Points& x, const Points& p, long max_flips) {
  const int nh = static_cast<int>(origin_.size());
  std::vector<int> stack;
  stack.reserve(nh / 2);
  // queued[h]: slot h is on the stack. A slot is checked for whatever edge it holds when popped;
  // an edge is pushed unless one of its two slots is already waiting. Every flip rewrites the
  // six slots of its quad and pushes the four outer edges, so no edge that may have turned
  // non-Delaunay is missed.
  std::vector<std::uint8_t> queued(nh, 0);
  auto push = [&](int h) {
    if (!queued[h] && !queued[twin_[h]]) {
      queued[h] = 1;
      stack.push_back(h);
    }
  };
  for (int h = 0; h < nh; ++h)
    if (h < twin_[h]) push(h);

  int flips = 0;
  while (!stack.empty()) {
    if (max_flips >= 0 && flips >= max_flips) break;
    const int h = stack.back();
    stack.pop_back();
    queued[h] = 0;
    const int t = twin_[h];
    const int h_bc = next(h), h_ca = prev(h);
    const int t_ad = next(t), t_db = prev(t);
    const int a = origin_[h], b = origin_[h_bc], c = origin_[h_ca], d = origin_[t_db];
    if (!violates<C>(p, a, b, c, d)) continue;
    // Forbidden flips. Degree: a and b each lose a link; 3 is the least a closed manifold allows.
    if (c == d || degree_[a] <= 3 || degree_[b] <= 3) continue;
    // Folding: both new triangles must face the way the quad does. The quad's vector area (sum of
    // the old triangles' area vectors) is the same for either diagonal, so it is a fair referee.
    {
      const Eigen::Vector3d xa = x.col(a), xb = x.col(b), xc = x.col(c), xd = x.col(d);
      const Eigen::Vector3d quad = (xb - xa).cross(xc - xa) + (xa - xb).cross(xd - xb);
      if (!((xa - xc).cross(xd - xc).dot(quad) > 0) || !((xb - xd).cross(xc - xd).dot(quad) > 0))
        continue;
    }
    // An existing link cd (e.g. around a degree-3 vertex or on a thin neck) would be doubled.
    if (has_edge(c, d)) continue;

    // Rewrite face h/3 as (c, a, d) and face t/3 as (d, b, c), both counter-clockwise like the
    // quad a -> d -> b -> c, and relink the four outer edges to their unchanged twins.
    const int o_bc = twin_[h_bc], o_ca = twin_[h_ca], o_ad = twin_[t_ad], o_db = twin_[t_db];
    const int s0 = h - h % 3, s1 = t - t % 3;
    auto link = [&](int u, int v) {
      twin_[u] = v;
      twin_[v] = u;
    };
    origin_[s0] = c;
    origin_[s0 + 1] = a;
    origin_[s0 + 2] = d;
    origin_[s1] = d;
    origin_[s1 + 1] = b;
    origin_[s1 + 2] = c;
    link(s0, o_ca);
    link(s0 + 1, o_ad);
    link(s0 + 2, s1 + 2);  // the new link d-c
    link(s1, o_db);
    link(s1 + 1, o_bc);
    vertex_halfedge_[c] = s0;
    vertex_halfedge_[a] = s0 + 1;
    vertex_halfedge_[d] = s1;
    vertex_halfedge_[b] = s1 + 1;
    --degree_[a];
    --degree_[b];
    ++degree_[c];
    ++degree_[d];
    ++flips;
    // The new link cd is Delaunay by construction (for `angles` its opposite angles sum to at most
    // 2 pi minus the old sum; for the sphere the orientation of abcd reverses), so only the outer
    // edges are suspect.
    push(s0);
    push(s0 + 1);
    push(s1);
    push(s1 + 1);
  }
  return flips;
}

int FlipMesh::flip_to_delaunay(const Points& x, FlipCriterion criterion, long max_flips) {
  check_points(x, "flip_to_delaunay");
  if (criterion == FlipCriterion::angles) return lawson<FlipCriterion::angles>(x, x, max_flips);
  return lawson<FlipCriterion::projected_sphere>(x, directions(x), max_flips);
}

int FlipMesh::count_non_delaunay(const Points& x, FlipCriterion criterion) const {
  check_points(x, "count_non_delaunay");
  const Points p = criterion == FlipCriterion::angles ? x : directions(x);
  int count = 0;
  for (int h = 0; h < static_cast<int>(origin_.size()); ++h) {
    const int t = twin_[h];
    if (h > t) continue;  // each edge once
    const int a = origin_[h], b = origin_[next(h)], c = origin_[prev(h)], d = origin_[prev(t)];
    count += criterion == FlipCriterion::angles
                 ? violates<FlipCriterion::angles>(p, a, b, c, d)
                 : violates<FlipCriterion::projected_sphere>(p, a, b, c, d);
  }
  return count;
}

int FlipMesh::count_folded(
    const Points& x, const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& outward) const {
  check_points(x, "count_folded");
  int count = 0;
  for (int f = 0; f < num_triangles(); ++f) {
    const Eigen::Vector3d x0 = x.col(origin_[3 * f]), x1 = x.col(origin_[3 * f + 1]),
                          x2 = x.col(origin_[3 * f + 2]);
    const Eigen::Vector3d n = (x1 - x0).cross(x2 - x0);
    if (!(n.dot(outward((x0 + x1 + x2) / 3.0)) > 0)) ++count;
  }
  return count;
}

}  // namespace erythro::mesh
