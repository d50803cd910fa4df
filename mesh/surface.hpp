#pragma once
// Closed triangulated surfaces: the spectrin network's topology (junctions, links, plaquettes,
// hinges) kept apart from its geometry (vertex positions).
//
// Conventions (used everywhere in erythro):
//  - vertex positions are the columns of a 3xN matrix, in nm;
//  - triangles (plaquettes) are listed counter-clockwise seen from outside, so the right-hand
//    normal (x1-x0)x(x2-x0) points out of the cell;
//  - a link is an unordered vertex pair {a<b}, shared by exactly two triangles;
//  - a hinge is the pair of triangles sharing a link: alpha = (a,b,c), beta = (b,a,d), both
//    counter-clockwise, so the shared link runs a->b in alpha and b->a in beta.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "base/error.hpp"

namespace erythro::mesh {

using Points = Eigen::Matrix<double, 3, Eigen::Dynamic>;
using Triangle = std::array<int, 3>;
using Link = std::array<int, 2>;

struct Hinge {
  int a, b;         // the shared link, oriented a->b as in triangle alpha
  int c, d;         // the vertex of alpha and of beta opposite the link
  int alpha, beta;  // triangle indices: alpha = (a,b,c), beta = (b,a,d) up to rotation
};

// Connectivity of a closed, connected, consistently oriented 2-manifold triangle mesh.
class Topology {
 public:
  Topology() = default;
  // Builds links, hinges and degrees from an indexed face list and validates it: indices in
  // range, no degenerate or duplicate faces, every edge shared by exactly two faces with
  // opposite orientation, manifold vertex fans, no unused vertex, one connected component.
  // Throws erythro::Error naming the offending face (by its index in `triangles`), edge or
  // vertex; `source` prefixes messages. The triangles are stored in a canonical order: each
  // rotated so its smallest vertex leads (orientation kept), the list sorted.
  static Topology from_triangles(int num_vertices, std::vector<Triangle> triangles,
                                 const std::string& source = "mesh");

  int num_vertices() const { return num_vertices_; }
  int num_links() const { return static_cast<int>(links_.size()); }
  int num_triangles() const { return static_cast<int>(triangles_.size()); }
  int num_hinges() const { return static_cast<int>(hinges_.size()); }
  const std::vector<Triangle>& triangles() const { return triangles_; }
  const std::vector<Link>& links() const { return links_; }
  const std::vector<Hinge>& hinges() const { return hinges_; }
  // Hinge i is the hinge of link i (a closed manifold has exactly one hinge per link), and
  // hinges()[i].a/b equal links()[i][0]/[1].
  // The link opposite vertex k of triangle t: triangle_links()[t][k] joins triangles()[t][k+1]
  // and triangles()[t][k+2]; it is also the index of that edge's hinge.
  const std::vector<std::array<int, 3>>& triangle_links() const { return triangle_links_; }
  // Degree (number of links) of each vertex.
  const std::vector<int>& degree() const { return degree_; }
  // Euler characteristic V - E + F (2 for the cell's genus-0 surface).
  int euler_characteristic() const { return num_vertices_ - num_links() + num_triangles(); }

 private:
  int num_vertices_ = 0;
  std::vector<Triangle> triangles_;
  std::vector<Link> links_;
  std::vector<Hinge> hinges_;
  std::vector<std::array<int, 3>> triangle_links_;
  std::vector<int> degree_;
};

// A network: topology plus current vertex positions (nm).
struct Surface {
  Topology topology;
  Points x;
};

// Builds a Surface and validates its geometry too: finite coordinates, no triangle of zero
// area, and outward orientation (positive enclosed volume). Throws erythro::Error.
Surface make_surface(Points x, std::vector<Triangle> triangles, const std::string& source = "mesh");

// Geometric checks of make_surface, for positions that changed after construction.
void validate_geometry(const Topology& topology, const Points& x, const std::string& source);

// Total area sum_alpha A_alpha and enclosed volume sum_alpha (x_alpha . n_alpha) A_alpha / 3
// (divergence theorem; the paper's Omega_total), in nm^2 and nm^3.
double total_area(const Topology& topology, const Points& x);
double enclosed_volume(const Topology& topology, const Points& x);

// Percent of vertices by degree: index d holds the share of degree-d vertices.
std::vector<double> degree_histogram(const std::vector<int>& degree);

// Renumbers vertices in Cuthill-McKee (breadth-first) order, so that linked vertices sit close
// in memory and in the numbering (few cache misses, narrow per-chunk gradient windows in the
// Energy). Geometry and energy are unchanged; only the numbering moves.
Surface reorder_for_locality(const Surface& surface);

}  // namespace erythro::mesh
