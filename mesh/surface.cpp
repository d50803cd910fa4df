#include "mesh/surface.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <sstream>

namespace erythro::mesh {
namespace {

std::string tri_str(const std::vector<Triangle>& t, int i) {
  std::ostringstream os;
  os << "triangle " << i << " (" << t[i][0] << ' ' << t[i][1] << ' ' << t[i][2] << ')';
  return os.str();
}

// Union-find over vertices, for the connected-component check.
struct DisjointSets {
  std::vector<int> parent;
  explicit DisjointSets(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  }
  void unite(int a, int b) { parent[find(a)] = find(b); }
};

}  // namespace

Topology Topology::from_triangles(int num_vertices, std::vector<Triangle> triangles,
                                  const std::string& source) {
  const std::string where = source + ": ";
  if (num_vertices < 4) throw Error(where + "a closed surface needs at least 4 vertices");
  const int nt = static_cast<int>(triangles.size());
  if (nt < 4) throw Error(where + "a closed surface needs at least 4 triangles");

  for (int t = 0; t < nt; ++t) {
    for (int v : triangles[t])
      if (v < 0 || v >= num_vertices)
        throw Error(where + tri_str(triangles, t) + " refers to vertex " + std::to_string(v) +
                    ", but there are only " + std::to_string(num_vertices) + " vertices");
    const auto& f = triangles[t];
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2])
      throw Error(where + tri_str(triangles, t) + " is degenerate (repeats a vertex)");
  }
  {  // duplicate faces: the same vertex set twice, in either orientation
    std::vector<std::pair<std::array<int, 3>, int>> sorted(nt);
    for (int t = 0; t < nt; ++t) {
      auto f = triangles[t];
      std::sort(f.begin(), f.end());
      sorted[t] = {f, t};
    }
    std::sort(sorted.begin(), sorted.end());
    for (int i = 1; i < nt; ++i)
      if (sorted[i].first == sorted[i - 1].first)
        throw Error(where + tri_str(triangles, sorted[i].second) + " duplicates " +
                    tri_str(triangles, sorted[i - 1].second));
  }

  // Canonical order: each triangle rotated so its smallest vertex leads (orientation kept), the
  // list sorted. Links and plaquettes are then listed by their smallest vertex, which the
  // Energy's chunked loops rely on for locality. Messages still name the input's face index.
  const std::vector<Triangle> input = triangles;
  std::vector<int> original(nt);
  {
    for (auto& f : triangles) std::rotate(f.begin(), std::min_element(f.begin(), f.end()), f.end());
    std::iota(original.begin(), original.end(), 0);
    std::sort(original.begin(), original.end(),
              [&](int a, int b) { return triangles[a] < triangles[b]; });
    std::vector<Triangle> sorted(nt);
    for (int t = 0; t < nt; ++t) sorted[t] = triangles[original[t]];
    triangles = std::move(sorted);
  }
  auto named = [&](int t) { return tri_str(input, original[t]); };

  // Directed edges grouped by their undirected key: each group must hold exactly two opposite
  // half-edges (closed, edge-manifold, consistently oriented).
  struct HalfEdge {
    int lo, hi, from, tri, corner;  // corner: the vertex of `tri` opposite this edge
  };
  std::vector<HalfEdge> half(3 * static_cast<size_t>(nt));
  for (int t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = triangles[t][(k + 1) % 3], b = triangles[t][(k + 2) % 3];
      half[3 * t + k] = {std::min(a, b), std::max(a, b), a, t, k};
    }
  std::sort(half.begin(), half.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return std::tie(x.lo, x.hi, x.tri) < std::tie(y.lo, y.hi, y.tri);
  });

  Topology top;
  top.num_vertices_ = num_vertices;
  top.triangle_links_.assign(nt, {-1, -1, -1});
  top.degree_.assign(num_vertices, 0);
  const size_t nh = half.size();
  for (size_t i = 0; i < nh;) {
    size_t j = i;
    while (j < nh && half[j].lo == half[i].lo && half[j].hi == half[i].hi) ++j;
    const std::string edge =
        "edge " + std::to_string(half[i].lo) + "-" + std::to_string(half[i].hi);
    if (j - i == 1)
      throw Error(where + edge + " belongs only to " + named(half[i].tri) +
                  ": the surface is open (has a boundary), but a cell must be closed");
    if (j - i > 2)
      throw Error(where + edge + " is shared by " + std::to_string(j - i) +
                  " triangles (non-manifold), e.g. " + named(half[i].tri) + ", " +
                  named(half[i + 1].tri) + " and " + named(half[i + 2].tri));
    const HalfEdge &h0 = half[i], &h1 = half[i + 1];
    if (h0.from == h1.from)
      throw Error(where + named(h0.tri) + " and " + named(h1.tri) + " traverse their shared " +
                  edge + " in the same direction: the orientation is inconsistent");
    // alpha is the triangle in which the link runs lo -> hi.
    const HalfEdge& ha = (h0.from == h0.lo) ? h0 : h1;
    const HalfEdge& hb = (h0.from == h0.lo) ? h1 : h0;
    const int link = static_cast<int>(top.links_.size());
    top.links_.push_back({h0.lo, h0.hi});
    top.hinges_.push_back(Hinge{h0.lo, h0.hi, triangles[ha.tri][ha.corner],
                                triangles[hb.tri][hb.corner], ha.tri, hb.tri});
    top.triangle_links_[ha.tri][ha.corner] = link;
    top.triangle_links_[hb.tri][hb.corner] = link;
    ++top.degree_[h0.lo];
    ++top.degree_[h0.hi];
    i = j;
  }
  for (int v = 0; v < num_vertices; ++v)
    if (top.degree_[v] == 0)
      throw Error(where + "vertex " + std::to_string(v) + " is not used by any triangle");

  // Vertex manifoldness: the triangles around each vertex must form a single fan. Walk the fan
  // from one incident triangle, across the links at v, and compare its length with the number
  // of incident triangles.
  {
    std::vector<int> incident(num_vertices, 0), first(num_vertices, -1);
    for (int t = 0; t < nt; ++t)
      for (int v : triangles[t]) {
        ++incident[v];
        if (first[v] < 0) first[v] = t;
      }
    for (int v = 0; v < num_vertices; ++v) {
      int t = first[v], steps = 0;
      do {
        const auto& f = triangles[t];
        const int k = (f[0] == v) ? 0 : (f[1] == v) ? 1 : 2;
        // The link from f[k+2] to v is opposite corner k+1; the next triangle of the fan is
        // the other triangle of its hinge.
        const Hinge& h = top.hinges_[top.triangle_links_[t][(k + 1) % 3]];
        t = h.alpha == t ? h.beta : h.alpha;
        ++steps;
      } while (t != first[v] && steps <= incident[v]);
      if (steps != incident[v])
        throw Error(where + "vertex " + std::to_string(v) + " is non-manifold: its " +
                    std::to_string(incident[v]) + " triangles form more than one fan");
    }
  }

  DisjointSets sets(num_vertices);
  for (const auto& l : top.links_) sets.unite(l[0], l[1]);
  int components = 0;
  for (int v = 0; v < num_vertices; ++v) components += (sets.find(v) == v);
  if (components != 1)
    throw Error(where + "the surface has " + std::to_string(components) +
                " connected components; a cell is one closed surface");

  top.triangles_ = std::move(triangles);
  const int chi = top.euler_characteristic();
  if (chi != 2)
    throw Error(where + "the surface has Euler characteristic " + std::to_string(chi) + " (genus " +
                std::to_string((2 - chi) / 2) +
                "); a cell membrane is a closed genus-0 surface (characteristic 2)");
  return top;
}

void validate_geometry(const Topology& topology, const Points& x, const std::string& source) {
  const std::string where = source + ": ";
  if (x.cols() != topology.num_vertices())
    throw Error(where + std::to_string(x.cols()) + " positions given for " +
                std::to_string(topology.num_vertices()) + " vertices");
  for (int v = 0; v < x.cols(); ++v)
    if (!x.col(v).allFinite())
      throw Error(where + "vertex " + std::to_string(v) + " has a non-finite coordinate");
  const auto& tris = topology.triangles();
  for (int t = 0; t < topology.num_triangles(); ++t) {
    const auto& f = tris[t];
    const Eigen::Vector3d e1 = x.col(f[1]) - x.col(f[0]), e2 = x.col(f[2]) - x.col(f[0]);
    const double scale =
        std::max({e1.squaredNorm(), e2.squaredNorm(), (x.col(f[2]) - x.col(f[1])).squaredNorm()});
    // Zero area to rounding: the plaquette term and the normals are undefined there.
    if (!(e1.cross(e2).norm() > 1e-12 * scale))
      throw Error(where + "the triangle with vertices (" + std::to_string(f[0]) + " " +
                  std::to_string(f[1]) + " " + std::to_string(f[2]) +
                  ") has zero area (collinear or coincident vertices)");
  }
  const double volume = enclosed_volume(topology, x);
  if (!(volume > 0))
    throw Error(where + "the triangles are oriented inward (enclosed volume " +
                (std::ostringstream() << volume).str() +
                " nm^3 is not positive); list every face counter-clockwise seen from outside");
}

Surface make_surface(Points x, std::vector<Triangle> triangles, const std::string& source) {
  Surface s;
  s.topology = Topology::from_triangles(static_cast<int>(x.cols()), std::move(triangles), source);
  validate_geometry(s.topology, x, source);
  s.x = std::move(x);
  return s;
}

double total_area(const Topology& topology, const Points& x) {
  double a = 0;
  for (const auto& f : topology.triangles())
    a += 0.5 * (x.col(f[1]) - x.col(f[0])).cross(x.col(f[2]) - x.col(f[0])).norm();
  return a;
}

double enclosed_volume(const Topology& topology, const Points& x) {
  // (x_alpha . n_alpha) A_alpha / 3 = x0 . (x1 x x2) / 6 for a triangle (x0, x1, x2).
  double v = 0;
  for (const auto& f : topology.triangles())
    v += x.col(f[0]).dot(Eigen::Vector3d(x.col(f[1])).cross(Eigen::Vector3d(x.col(f[2]))));
  return v / 6.0;
}

std::vector<double> degree_histogram(const std::vector<int>& degree) {
  std::vector<double> h;
  for (int d : degree) {
    if (d >= static_cast<int>(h.size())) h.resize(d + 1, 0.0);
    h[d] += 1.0;
  }
  for (double& v : h) v *= 100.0 / static_cast<double>(degree.size());
  return h;
}

namespace {

// Vertices in breadth-first order from `start`, neighbours visited by increasing degree
// (Cuthill-McKee). Returns the order; `last` receives the last vertex reached.
std::vector<int> breadth_first_order(const std::vector<std::vector<int>>& adj, int start,
                                     int& last) {
  const int n = static_cast<int>(adj.size());
  std::vector<int> order;
  order.reserve(n);
  std::vector<char> seen(n, 0);
  order.push_back(start);
  seen[start] = 1;
  for (size_t head = 0; head < order.size(); ++head)
    for (int w : adj[order[head]])
      if (!seen[w]) {
        seen[w] = 1;
        order.push_back(w);
      }
  last = order.back();
  return order;
}

}  // namespace

Surface reorder_for_locality(const Surface& surface) {
  // Cuthill-McKee from a pseudo-peripheral vertex: on a closed surface the breadth-first fronts
  // are rings, so every link joins vertices at most about two rings apart in the numbering
  // (bandwidth ~ 2 x the longest ring, a few hundred for the paper's network). Neighbours then
  // sit close in memory, and the Energy's chunks of elements touch narrow vertex windows.
  const Topology& top = surface.topology;
  const int n = top.num_vertices();
  std::vector<std::vector<int>> adj(n);
  for (const auto& l : top.links()) {
    adj[l[0]].push_back(l[1]);
    adj[l[1]].push_back(l[0]);
  }
  const auto& degree = top.degree();
  for (auto& a : adj)
    std::sort(a.begin(), a.end(),
              [&](int u, int w) { return degree[u] != degree[w] ? degree[u] < degree[w] : u < w; });
  int far = 0, farther = 0;
  breadth_first_order(adj, 0, far);
  const std::vector<int> order = breadth_first_order(adj, far, farther);

  std::vector<int> new_index(n);
  Points x(3, n);
  for (int i = 0; i < n; ++i) {
    new_index[order[i]] = i;
    x.col(i) = surface.x.col(order[i]);
  }
  std::vector<Triangle> tris = top.triangles();
  for (auto& f : tris)
    for (int& v : f) v = new_index[v];
  Surface out;
  out.topology = Topology::from_triangles(n, std::move(tris), "reordered mesh");
  out.x = std::move(x);
  return out;
}

}  // namespace erythro::mesh
