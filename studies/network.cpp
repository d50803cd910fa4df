#include "studies/network.hpp"

#include "mesh/generators.hpp"

namespace erythro::studies {

mesh::Surface paper_network(uint64_t seed) {
  const mesh::Surface ico = mesh::icosphere(6, mesh::Eq14Surface::sphere().R);
  return mesh::reorder_for_locality(mesh::decimate(ico, 12289, seed));
}

}  // namespace erythro::studies
