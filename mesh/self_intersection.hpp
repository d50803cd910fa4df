#pragma once
// Whether a closed triangle mesh intersects itself: two triangles that cross, or that touch
// anywhere but at the vertex or edge they share. A cell membrane cannot pass through itself,
// and the energy of Eq. 1 does not see it (no term penalizes it), so a self-intersecting network
// would be relaxed and stretched as if it were a cell. Checked when a network is read from a
// file. CGAL's Polygon_mesh_processing does the work; it is defined in closest_point.cpp, the
// CGAL translation unit of the mesh geometry queries (CGAL is slow to compile, so mesh/ keeps it
// in few translation units).
#include <string>
#include <vector>

#include "mesh/surface.hpp"

namespace erythro::mesh {

// Throws erythro::Error if the triangles intersect each other: "source: triangles i (a b c) and
// j (d e f) intersect (and n more pairs): the surface is self-intersecting", i and j indices
// into `triangles` (the file's face order). The mesh must be a valid closed manifold
// (make_surface). Cost: about one box-intersection sweep over the triangles, O(T log T).
void check_self_intersections(const Points& x, const std::vector<Triangle>& triangles,
                              const std::string& source);

}  // namespace erythro::mesh
