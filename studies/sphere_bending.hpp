#pragma once
// Bending energy of icospheres (Eq. 4, theta0 = 0) against the continuum and the small-angle
// prediction for the tessellation at hand (docs/validation.md).
#include <vector>

#include "core/parameters.hpp"
#include "mesh/surface.hpp"

namespace erythro::studies {

struct SphereBendingRow {
  int level, vertices;
  double energy_pN_nm;     // Eq. 4 summed by the code's own Energy
  double predicted_pN_nm;  // k/(2R^2) sum_h l*_h^2, l* = (e/2)(cot a + cot b)
  double shape_factor;     // predicted / (8 pi kappa), 1 for equilateral triangles
};

// Small-angle prediction of Eq. 4 on a sphere of radius R: the normals of two plaquettes
// inscribed in the sphere point at their circumcentres, so theta_h ~ l*_h / R with l*_h the
// distance between the circumcentres of the unfolded pair (the Voronoi dual link). Independent
// of the normals the energy uses.
double predicted_sphere_bending(const mesh::Surface& s, double radius, double k_bend_pN_nm);

// Levels min_level..max_level of the icosphere of the given radius (nm); only k_bend is taken
// from p (Eq. 4, theta0 = 0, every other term off).
std::vector<SphereBendingRow> sphere_bending_table(const core::Parameters& p, int min_level,
                                                   int max_level, double radius);

}  // namespace erythro::studies
