// The only CGAL translation unit of erythro (CGAL is slow to compile): Delaunay triangulation of
// star-shaped point sets through their radial projection onto the unit sphere. Used to
// retriangulate the randomly decimated icosahedron network (paper, "Network generation": 12,289
// of 40,962 vertices deleted before the liquid is melted).
#include <CGAL/Delaunay_triangulation_on_sphere_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Projection_on_sphere_traits_3.h>
#include <CGAL/Spatial_sort_traits_adapter_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/property_map.h>
#include <CGAL/spatial_sort.h>

#include <cmath>
#include <string>
#include <vector>

#include "mesh/generators.hpp"

namespace erythro::mesh {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
// The projection traits take arbitrary (non-zero) 3-D points and evaluate every predicate on
// their projection onto the unit sphere, so we can insert the cell's positions directly.
using Traits = CGAL::Projection_on_sphere_traits_3<K>;
// Index of the input point, to map CGAL vertices back to our numbering. A struct because CGAL
// leaves a plain int info uninitialized, and -1 must mark "not yet assigned".
struct Index {
  int i = -1;
};
using Vb = CGAL::Triangulation_vertex_base_with_info_2<
    Index, Traits, CGAL::Triangulation_on_sphere_vertex_base_2<Traits>>;
using Fb = CGAL::Triangulation_on_sphere_face_base_2<Traits>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Dtos = CGAL::Delaunay_triangulation_on_sphere_2<Traits, Tds>;

std::string point_str(const Points& x, int i) {
  return "point " + std::to_string(i) + " (" + std::to_string(x(0, i)) + ", " +
         std::to_string(x(1, i)) + ", " + std::to_string(x(2, i)) + ")";
}

}  // namespace

Surface triangulate_star_shaped(const Points& x, const std::string& source) {
  const std::string where = source + ": ";
  const int n = static_cast<int>(x.cols());
  if (n < 4)
    throw Error(where + "cannot triangulate " + std::to_string(n) +
                " points: a closed surface needs at least 4");
  std::vector<K::Point_3> dir(n);
  for (int i = 0; i < n; ++i) {
    if (!x.col(i).allFinite()) throw Error(where + point_str(x, i) + " is not finite");
    const double r = x.col(i).norm();
    if (!(r > 0)) throw Error(where + point_str(x, i) + " is at the origin: it has no direction");
    dir[i] = K::Point_3(x(0, i) / r, x(1, i) / r, x(2, i) / r);
  }

  // Insert along a Hilbert curve (with CGAL's deterministic biased randomization), each point
  // located from the previous one: O(n log n) whatever the input order. The result
  // does not depend on the order: cocircular ties are broken by CGAL's symbolic perturbation on
  // the lexicographic order of the points.
  std::vector<std::size_t> order(n);  // size_t: the key type of CGAL's pointer property map
  for (int i = 0; i < n; ++i) order[i] = i;
  using Map = CGAL::Pointer_property_map<K::Point_3>::type;
  CGAL::spatial_sort(order.begin(), order.end(),
                     CGAL::Spatial_sort_traits_adapter_3<K, Map>(CGAL::make_property_map(dir)));

  Dtos dt;
  const auto make_point = dt.geom_traits().construct_point_on_sphere_2_object();
  Dtos::Face_handle hint;
  for (const std::size_t oi : order) {
    const int i = static_cast<int>(oi);
    const Dtos::Vertex_handle v =
        dt.insert(make_point(K::Point_3(x(0, i), x(1, i), x(2, i))), hint);
    if (v == Dtos::Vertex_handle())
      throw Error(where + point_str(x, i) + " was rejected by the sphere triangulation");
    // A point within ~2^-23 rad of an existing one is merged with it (CGAL's precision bound for
    // double coordinates): the retriangulated network would silently lose a vertex.
    if (v->info().i >= 0)
      throw Error(where + point_str(x, i) + " and " + point_str(x, v->info().i) +
                  " have the same direction from the origin (to ~1e-7 rad), so the sphere "
                  "triangulation merges them");
    v->info().i = i;
    hint = v->face();
  }
  if (static_cast<int>(dt.number_of_vertices()) != n)
    throw Error(where + "the sphere triangulation kept " + std::to_string(dt.number_of_vertices()) +
                " of " + std::to_string(n) + " points (coincident directions)");
  if (dt.dimension() < 2)
    throw Error(where + "the " + std::to_string(n) +
                " points lie on one great circle through the origin: they do not span a closed "
                "surface");

  std::vector<Triangle> tris;
  tris.reserve(dt.number_of_faces());
  int ghosts = 0;
  double orientation_sum = 0;
  for (auto f : dt.all_face_handles()) {
    if (dt.is_ghost(f)) {
      ++ghosts;
      continue;
    }
    const Triangle t = {f->vertex(0)->info().i, f->vertex(1)->info().i, f->vertex(2)->info().i};
    tris.push_back(t);
    const Eigen::Vector3d a(dir[t[0]].x(), dir[t[0]].y(), dir[t[0]].z());
    const Eigen::Vector3d b(dir[t[1]].x(), dir[t[1]].y(), dir[t[1]].z());
    const Eigen::Vector3d c(dir[t[2]].x(), dir[t[2]].y(), dir[t[2]].z());
    orientation_sum += a.dot(b.cross(c));
  }
  // Ghost faces fill the part of the sphere not covered by the triangulation: they exist only if
  // all points lie in one closed hemisphere, i.e. the points do not surround the origin.
  if (ghosts > 0)
    throw Error(where +
                "the points do not surround the origin (they lie in one hemisphere of "
                "directions), so they are not a star-shaped closed surface about it");
  // CGAL keeps all faces consistently oriented; orient them outward (CCW seen from outside,
  // positive det(x0, x1, x2)) as a whole. make_surface then checks each face's geometry.
  if (orientation_sum < 0)
    for (auto& t : tris) std::swap(t[1], t[2]);
  return make_surface(x, std::move(tris), source);
}

}  // namespace erythro::mesh
