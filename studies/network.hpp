#pragma once
// The networks the studies start from.
#include <cstdint>
#include <string>
#include <vector>

#include "core/energy.hpp"
#include "mesh/surface.hpp"

namespace erythro::studies {

// The paper's starting network (section "Cytoskeleton structure generation"): the level-6
// icosahedron network (40,962 vertices) on the Eq. 14 sphere (R = 3.27 um), with 12,289
// vertices deleted at random (seeded) and the rest retriangulated: 28,673 vertices. Numbered
// for memory locality.
mesh::Surface paper_network(uint64_t seed = 1);

// The same construction at any size: the level-`level` icosahedron network on the Eq. 14 sphere,
// decimated at random to `vertices` vertices (the paper's: level 6, 28,673).
mesh::Surface sphere_network(int level, int vertices, uint64_t seed = 1);

double mean_link_length(const mesh::Surface& s);

// A network read from a file, as `erythro energy` and `erythro relax` take it: the surface, the
// reference geometry (the surface itself, or `reference_mesh` with the same triangles) and the
// tweezers load of `tweezers_force` pN (none if 0).
struct NetworkInput {
  mesh::Surface surface;
  mesh::Points reference;
  std::vector<core::PointLoad> loads;
};
NetworkInput read_network(const std::string& mesh, const std::string& reference_mesh,
                          double tweezers_force);

}  // namespace erythro::studies
