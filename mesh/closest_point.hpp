#pragma once
// Closest point on a closed triangle mesh, through CGAL's AABB tree. Used to pull particles back
// onto a triangulated cell shape (e.g. while re-liquefying a network on a shape that has no
// analytic form). CGAL stays in closest_point.cpp (slow to compile): the tree hides behind a
// pointer.
//
// Conventions as in mesh/surface.hpp: positions in nm, triangles counter-clockwise from outside.
#include <Eigen/Core>
#include <memory>

#include "mesh/surface.hpp"

namespace erythro::mesh {

class TriangleMeshSurface {
 public:
  // Copies the geometry (later changes to `surface` are not seen) and builds the tree and its
  // distance-query accelerator at once, so that closest() only reads. Throws erythro::Error if the
  // positions do not match the topology or are not finite; otherwise `surface` must be valid
  // (make_surface).
  explicit TriangleMeshSurface(const Surface& surface);
  ~TriangleMeshSurface();
  TriangleMeshSurface(TriangleMeshSurface&&) noexcept;
  TriangleMeshSurface& operator=(TriangleMeshSurface&&) noexcept;

  struct Hit {
    Eigen::Vector3d point;   // the closest point of the mesh (nm)
    Eigen::Vector3d normal;  // unit outward normal of the triangle hit
    int triangle;            // index into the Surface's topology.triangles()
  };
  // The point of the mesh closest to p (p finite, else erythro::Error). On an edge or a vertex the
  // triangle reported is one of those sharing it. Thread-safe: concurrent calls on one object
  // are fine (CGAL's const queries on a built tree only read it; the lazy builds they could
  // trigger were done in the constructor, and CGAL guards them with a mutex anyway).
  Hit closest(const Eigen::Vector3d& p) const;
  // The same, with a triangle near the answer (e.g. the last one of a moving point; -1: none):
  // its centroid bounds the search, which then visits only a few tree nodes.
  Hit closest(const Eigen::Vector3d& p, int hint_triangle) const;

  int num_triangles() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace erythro::mesh
