// The second CGAL translation unit of erythro (after delaunay.cpp): geometric queries on closed
// meshes. An AABB tree over the triangles for closest-point queries, and the self-intersection
// test (mesh/self_intersection.hpp).
#include "mesh/closest_point.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "mesh/self_intersection.hpp"

namespace erythro::mesh {
namespace {

// Closest-point queries only construct points (no predicate decides topology), so the plain
// double kernel is enough and faster than the filtered one.
using K = CGAL::Simple_cartesian<double>;
using Iterator = std::vector<K::Triangle_3>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<K, Iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

K::Point_3 point(const Eigen::Vector3d& p) {
  return K::Point_3(p.x(), p.y(), p.z());
}

}  // namespace

struct TriangleMeshSurface::Impl {
  // The tree refers to the triangles through iterators: they must not move once it is built
  // (Impl lives behind a pointer, so moving the TriangleMeshSurface does not move them).
  std::vector<K::Triangle_3> triangles;
  std::vector<Eigen::Vector3d> normals;  // unit, outward
  Tree tree;
};

TriangleMeshSurface::TriangleMeshSurface(const Surface& surface) : impl_(std::make_unique<Impl>()) {
  const Topology& topo = surface.topology;
  const Points& x = surface.x;
  if (x.cols() != topo.num_vertices())
    throw Error("TriangleMeshSurface: " + std::to_string(x.cols()) + " positions for a mesh of " +
                std::to_string(topo.num_vertices()) + " vertices");
  if (topo.num_triangles() == 0) throw Error("TriangleMeshSurface: the mesh has no triangles");
  if (!x.allFinite()) throw Error("TriangleMeshSurface: non-finite vertex positions");
  impl_->triangles.reserve(topo.num_triangles());
  impl_->normals.reserve(topo.num_triangles());
  for (const Triangle& t : topo.triangles()) {
    const Eigen::Vector3d a = x.col(t[0]), b = x.col(t[1]), c = x.col(t[2]);
    impl_->triangles.emplace_back(point(a), point(b), point(c));
    impl_->normals.push_back((b - a).cross(c - a).normalized());  // CCW from outside: outward
  }
  impl_->tree.insert(impl_->triangles.cbegin(), impl_->triangles.cend());
  // Build both the tree and the k-d tree behind distance queries now: otherwise the first query
  // builds them, and a const object should not change under concurrent readers.
  impl_->tree.build();
  impl_->tree.accelerate_distance_queries();
}

TriangleMeshSurface::~TriangleMeshSurface() = default;
TriangleMeshSurface::TriangleMeshSurface(TriangleMeshSurface&&) noexcept = default;
TriangleMeshSurface& TriangleMeshSurface::operator=(TriangleMeshSurface&&) noexcept = default;

int TriangleMeshSurface::num_triangles() const {
  return static_cast<int>(impl_->triangles.size());
}

TriangleMeshSurface::Hit TriangleMeshSurface::closest(const Eigen::Vector3d& p) const {
  if (!p.allFinite())
    throw Error("TriangleMeshSurface::closest: query point (" + std::to_string(p.x()) + ", " +
                std::to_string(p.y()) + ", " + std::to_string(p.z()) + ") is not finite");
  const auto [q, it] = impl_->tree.closest_point_and_primitive(point(p));
  const int t = static_cast<int>(it - impl_->triangles.cbegin());
  return {Eigen::Vector3d(q.x(), q.y(), q.z()), impl_->normals[t], t};
}

TriangleMeshSurface::Hit TriangleMeshSurface::closest(const Eigen::Vector3d& p, int hint) const {
  if (hint < 0 || hint >= num_triangles()) return closest(p);
  if (!p.allFinite()) return closest(p);  // throws with the message
  const K::Triangle_3& h = impl_->triangles[hint];
  const K::Point_3 c = CGAL::centroid(h[0], h[1], h[2]);
  const auto [q, it] = impl_->tree.closest_point_and_primitive(
      point(p), std::make_pair(c, impl_->triangles.cbegin() + hint));
  const int t = static_cast<int>(it - impl_->triangles.cbegin());
  return {Eigen::Vector3d(q.x(), q.y(), q.z()), impl_->normals[t], t};
}

void check_self_intersections(const Points& x, const std::vector<Triangle>& triangles,
                              const std::string& source) {
  // Whether two triangles cross is a predicate that decides the answer, so the filtered exact
  // kernel: with plain doubles, nearly coplanar neighbours could be called intersecting.
  using Epick = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Mesh = CGAL::Surface_mesh<Epick::Point_3>;
  Mesh m;
  m.reserve(static_cast<Mesh::size_type>(x.cols()),
            static_cast<Mesh::size_type>(3 * triangles.size() / 2),
            static_cast<Mesh::size_type>(triangles.size()));
  for (Eigen::Index v = 0; v < x.cols(); ++v)
    m.add_vertex(Epick::Point_3(x(0, v), x(1, v), x(2, v)));
  // Faces in the given order, so that face i of the Surface_mesh is triangles[i].
  for (const Triangle& t : triangles) {
    const Mesh::Face_index f =
        m.add_face(Mesh::Vertex_index(t[0]), Mesh::Vertex_index(t[1]), Mesh::Vertex_index(t[2]));
    if (f == Mesh::null_face())
      throw Error(source +
                  ": check_self_intersections needs a closed manifold mesh (make_surface)");
  }
  std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> pairs;
  CGAL::Polygon_mesh_processing::self_intersections(m, std::back_inserter(pairs));
  if (pairs.empty()) return;
  // The pair with the smallest indices, so that the message does not depend on CGAL's order.
  std::vector<std::pair<int, int>> p;
  p.reserve(pairs.size());
  for (const auto& [a, b] : pairs) {
    const int i = static_cast<int>(a.idx()), j = static_cast<int>(b.idx());
    p.emplace_back(std::min(i, j), std::max(i, j));
  }
  const auto [i, j] = *std::min_element(p.begin(), p.end());
  auto named = [&](int t) {
    const Triangle& f = triangles[t];
    return std::to_string(t) + " (" + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " +
           std::to_string(f[2]) + ")";
  };
  std::string more;
  if (p.size() > 1) more = " (and " + std::to_string(p.size() - 1) + " more pairs)";
  throw Error(source + ": triangles " + named(i) + " and " + named(j) + " intersect" + more +
              ": the surface is self-intersecting, but a cell membrane cannot pass through "
              "itself");
}

}  // namespace erythro::mesh
