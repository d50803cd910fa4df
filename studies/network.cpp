#include "studies/network.hpp"

#include <cmath>
#include <string>

#include "mesh/error.hpp"
#include "mesh/generators.hpp"
#include "mesh/io.hpp"

namespace erythro::studies {

mesh::Surface sphere_network(int level, int vertices, uint64_t seed) {
  const mesh::Surface ico = mesh::icosphere(level, mesh::Eq14Surface::sphere().R);
  const int n = ico.topology.num_vertices();
  if (vertices < 12 || vertices > n)
    throw Error("network: " + std::to_string(vertices) + " vertices asked of the level-" +
                std::to_string(level) + " icosahedron network, which has " + std::to_string(n));
  return mesh::reorder_for_locality(mesh::decimate(ico, n - vertices, seed));
}

mesh::Surface paper_network(uint64_t seed) {
  return sphere_network(6, 28673, seed);
}

double mean_link_length(const mesh::Surface& s) {
  double sum = 0;
  for (const auto& l : s.topology.links()) sum += (s.x.col(l[0]) - s.x.col(l[1])).norm();
  return sum / s.topology.num_links();
}

NetworkInput read_network(const std::string& mesh, const std::string& reference_mesh,
                          double tweezers_force) {
  NetworkInput in{mesh::read_surface(mesh), {}, {}};
  in.reference = in.surface.x;
  if (!reference_mesh.empty()) {
    const mesh::Surface r = mesh::read_surface(reference_mesh);
    if (r.topology.triangles() != in.surface.topology.triangles())
      throw Error(reference_mesh + ": the reference mesh must have the same triangles as " + mesh);
    in.reference = r.x;
  }
  if (tweezers_force != 0) in.loads = core::tweezers_loads(in.surface.x, tweezers_force);
  return in;
}

}  // namespace erythro::studies
