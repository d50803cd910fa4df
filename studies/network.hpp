#pragma once
// The networks the studies start from.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/energy.hpp"
#include "mesh/surface.hpp"
#include "studies/scene.hpp"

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

// Where a study's network comes from: a file, or the paper's construction (sphere_network) left
// on the sphere or mapped onto the biconcave Eq. 14 surface by equal areas. A scene's
// [network] table has the same names.
struct NetworkSpec {
  std::string mesh;                 // a network file (.off or .ply); empty: generated
  std::string reference_mesh;       // with a file: the reference geometry [the file itself]
  int level = 6;                    // generated: icosahedron level before decimation
  int vertices = 28673;             // generated: vertices kept
  uint64_t seed = 1;                // generated: decimation seed
  std::string shape = "biconcave";  // generated: "sphere" or "biconcave"
  // Whether the parameters are coarse-grained to the network's mean link length
  // (Parameters::coarse_grained); unset: for generated networks other than the paper's size.
  std::optional<bool> coarse_grain;

  // The [network] keys of a scene over these defaults.
  static NetworkSpec from_scene(const Scene& scene, NetworkSpec defaults);
  bool generated() const { return mesh.empty(); }
  // One line for logs: "28,673-vertex network (level 6, seed 1) on the biconcave surface".
  std::string describe() const;
};

// The start of a study: the network, its reference geometry (the start itself for a generated
// network: stress-free there with Reference::per_link) and the mean link length of the
// generated sphere network (for coarse-graining; 0 for files).
struct StartNetwork {
  mesh::Surface surface;
  mesh::Points reference;
  double mean_link_nm = 0;
  bool coarse_grain = false;
};
StartNetwork make_network(const NetworkSpec& spec);

}  // namespace erythro::studies
