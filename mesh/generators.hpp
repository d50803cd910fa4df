#pragma once
// Network generators: icosahedron subdivision, seeded random decimation with retriangulation,
// and the paper's Eq. 14 parametric surfaces (sphere, Evans-Skalak biconcave, linear morph).
#include <cstdint>

#include "mesh/surface.hpp"

namespace erythro::mesh {

// Icosahedron subdivided `level` times (each triangle into four), vertices projected onto the
// sphere of `radius` nm centred at the origin. Level L has 10*4^L + 2 vertices (level 6: 40,962,
// the paper's starting network). Outward orientation.
Surface icosphere(int level, double radius);

// Paper Eq. 14, an axisymmetric closed surface about the y axis:
//   y = +-R sqrt(1 - rho^2) (c0 + c1 rho^2 + c2 rho^4),   rho^2 = (x^2 + z^2) / R^2.
// Lengths in nm.
struct Eq14Surface {
  double R, c0, c1, c2;
  static Eq14Surface sphere();     // (3.27 um, 1, 0, 0): area 134.4 um^2, volume 146.5 um^3
  static Eq14Surface biconcave();  // Evans-Skalak (3.91 um, 0.1035805, 1.001279, -0.561381)
  // Linear interpolation of the parameters, t in [0,1]: sphere() at 0, biconcave() at 1.
  static Eq14Surface morph(double t);
  // Half-thickness y(r) >= 0 at radial distance r = sqrt(x^2+z^2) in [0, R].
  double half_thickness(double r) const;
  // Radial projection from the origin: the point of the surface on the ray through p (p != 0).
  // The surfaces of the morph are star-shaped about the origin, so the point is unique.
  Eigen::Vector3d project_radially(const Eigen::Vector3d& p) const;
  // Area (nm^2) and volume (nm^3) of the analytic surface, by adaptive quadrature.
  double area() const;
  double volume() const;
  // Point of the meridian C(u) = (R sin u, R cos u P(sin^2 u)), u in [0, pi] from the top pole
  // to the bottom one, as (r, y); and the distance (nm) from p to the surface.
  Eigen::Vector2d meridian(double u) const;
  double distance(const Eigen::Vector3d& p) const;
};

// Maps a network on a sphere centred at the origin onto an Eq. 14 surface by an equal-area map:
// a vertex keeps its azimuth about the y axis and its fraction of the area measured from the top
// pole, (1 - cos theta) / 2, so that a network evenly spread on the sphere stays evenly spread
// (radial projection instead stretches the links at a biconcave rim beyond Lmax).
Surface map_equal_area(const Surface& sphere, const Eq14Surface& surface);

// Moves every vertex radially onto `surface` (topology unchanged).
Surface project_onto(const Surface& s, const Eq14Surface& surface);

// Deletes `count` vertices chosen uniformly at random (std::mt19937_64 seeded with `seed`;
// reproducible on every platform) and retriangulates the remaining points by the Delaunay
// triangulation of their radial projection onto the unit sphere (CGAL). Positions of kept
// vertices are unchanged. The input must be star-shaped about the origin.
Surface decimate(const Surface& s, int count, uint64_t seed);

// Triangulates points star-shaped about the origin: Delaunay triangulation of their radial
// projection onto the unit sphere (CGAL), returned outward-oriented. Throws if fewer than 4
// points or if the points are all on one great circle.
Surface triangulate_star_shaped(const Points& x, const std::string& source = "triangulation");

}  // namespace erythro::mesh
