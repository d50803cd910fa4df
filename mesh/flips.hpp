#pragma once
// Lawson edge flips to a Delaunay triangulation of a closed triangle mesh whose vertices move.
// Used to keep a liquid network's topology current while its particles move (the paper's
// "Network generation": the topology is the surface Delaunay triangulation, kept up to date by
// edge flips), and to remodel ("re-liquefy") a network on any closed triangulated shape.
//
// Conventions as in mesh/surface.hpp: positions are the columns of a 3xN matrix (nm); triangles
// are counter-clockwise seen from outside, and every flip keeps that orientation.
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "mesh/surface.hpp"

namespace erythro::mesh {

// When an edge ab, shared by the triangles abc and bad, counts as Delaunay.
enum class FlipCriterion {
  // The two angles opposite the edge (at c in abc and at d in bad, measured in 3-D) sum to at
  // most pi. Works on any surface; on a plane it is the empty-circumcircle property.
  angles,
  // Delaunay of the radial projection onto the unit sphere: d's direction lies on the inner
  // (origin) side of the plane through the directions of a, b, c, i.e. outside the spherical
  // circumcircle of abc. For surfaces star-shaped about the origin; the fixed point of the
  // flips is the triangulation mesh::triangulate_star_shaped builds (up to cocircular ties).
  projected_sphere
};

// A closed, oriented triangle mesh as half-edges in flat arrays, for fast repeated flipping.
// Only the connectivity is stored: positions are passed to each call, so the same FlipMesh
// follows a moving set of particles.
class FlipMesh {
 public:
  explicit FlipMesh(const Topology& topology);

  // Flips non-Delaunay edges until none is left or `max_flips` flips were done (a negative value:
  // no limit). Starts from every edge; after each flip the four outer edges of the flipped quad
  // become suspect again (Lawson's algorithm). A violation must exceed a relative 1e-12 to count,
  // so that cocircular quads (e.g. a planar square) do not flip back and forth.
  // A flip is never done when it would create an edge that already exists, leave a vertex with
  // degree < 3, or fold the mesh: each new triangle's area vector must have a positive dot
  // product with the vector area of the quad (the sum of the two old triangles' area vectors).
  // Such an edge stays non-Delaunay. Returns the number of flips done. `x` is 3 x num_vertices().
  // Termination: with `projected_sphere` every flip adds the tetrahedron abcd to the signed
  // volume of the polyhedron of unit directions, so no state recurs. With `angles` on a curved
  // surface there is no such guarantee (the flips change the surface itself); each flip leaves
  // its new edge's angle sum below pi, so no edge flips straight back, and `max_flips` bounds the
  // work in any case.
  // Moves should leave the mesh unfolded, as a liquid's repulsion and short time steps do: a few
  // triangles that a vertex has crossed are often repaired, but Lawson flips cannot untangle a
  // folded mesh in general. If count_folded() > 0 after flipping, retriangulate
  // (triangulate_star_shaped) instead.
  int flip_to_delaunay(const Points& x, FlipCriterion criterion, long max_flips = -1);

  int num_vertices() const { return static_cast<int>(vertex_halfedge_.size()); }
  int num_triangles() const { return static_cast<int>(origin_.size() / 3); }
  // Current faces, counter-clockwise from outside (face t of the input keeps index t until a
  // flip rewrites it).
  std::vector<Triangle> triangles() const;
  // Current vertex degrees (number of links).
  std::vector<int> degrees() const { return degree_; }
  // The current connectivity as a validated Topology (Topology::from_triangles, canonical order).
  Topology topology(const std::string& source = "flipped network") const;

  // Number of triangles whose normal (x1-x0)x(x2-x0) points against `outward` evaluated at the
  // triangle centroid (dot <= 0): a folded mesh after too large moves.
  int count_folded(const Points& x,
                   const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& outward) const;
  // Number of edges violating `criterion` (with the same tolerance as flip_to_delaunay): 0 after
  // a complete flip_to_delaunay, apart from edges whose flip is forbidden.
  int count_non_delaunay(const Points& x, FlipCriterion criterion) const;

 private:
  // Half-edge h belongs to face h/3 and runs from origin_[h] to origin_[next(h)], so
  // origin_[3t..3t+2] is triangle t.
  static int next(int h) { return h % 3 == 2 ? h - 2 : h + 1; }
  static int prev(int h) { return h % 3 == 0 ? h + 2 : h - 1; }
  bool has_edge(int u, int v) const;
  template <FlipCriterion C>
  int lawson(const Points& x, const Points& p, long max_flips);  // flip loop, in flips.cpp
  void check_points(const Points& x, const char* what) const;

  std::vector<int> origin_;           // per half-edge: its start vertex
  std::vector<int> twin_;             // per half-edge: the opposite half-edge
  std::vector<int> vertex_halfedge_;  // per vertex: one outgoing half-edge
  std::vector<int> degree_;           // per vertex
};

}  // namespace erythro::mesh
