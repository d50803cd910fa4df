#pragma once
// The networks the studies start from.
#include <cstdint>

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

}  // namespace erythro::studies
