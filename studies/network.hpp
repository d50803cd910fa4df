#pragma once
// The networks the studies start from.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/energy.hpp"
#include "mesh/surface.hpp"
#include "studies/mesh_units.hpp"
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

// The coarse-graining rule (docs/model.md, "Coarse-graining"): a network is at the scale of the
// parameters when its mean link length is within kCoarseGrainTolerance (relative) of their L0,
// and then keeps L0; any other network is coarse-grained to its own mean link length
// (Parameters::coarse_grained). 5% keeps the paper's 28,673-vertex network (mean link 1.024 L0)
// at L0 = 75 nm, as the paper ran it, and bounds the moduli's departure from the parameters'
// where L0 is kept: with the per-link reference a plaquette's moduli scale about as L0/L0_i.
inline constexpr double kCoarseGrainTolerance = 0.05;
bool needs_coarse_graining(double mean_link_nm, double L0_nm);

// In-plane shear energy (pN nm) of the network's triangles, each measured against the
// equilateral triangle of its own area, as a 2-D neo-Hookean solid of shear modulus mu
// (pN/nm): W = mu/2 (I1 - 2) A with I1 = sum l^2 / (2 sqrt(3) A) for side lengths l, so
// E = mu/2 sum_t (sum l^2 / (2 sqrt 3) - 2 A_t). Zero only for equilateral triangles; no
// hydrostatic part. Compares how much shear a network stores on a shape (paper: the
// icosahedron network's disclinations versus the liquefied network).
double triangle_shear_energy(const mesh::Topology& topology, const mesh::Points& x,
                             double mu_pN_per_nm);

// A network read from a file, as `erythro energy` and `erythro relax` take it: the surface, the
// reference geometry (the surface itself, or `reference_mesh` with the same triangles) and the
// tweezers load of `tweezers_force` pN (none if 0). Both files are scaled to nm by the same
// factor, `units.factor` of the mesh's area (studies/mesh_units.hpp).
struct NetworkInput {
  mesh::Surface surface;
  mesh::Points reference;
  std::vector<core::PointLoad> loads;
};
NetworkInput read_network(const std::string& mesh, const std::string& reference_mesh,
                          double tweezers_force, const MeshUnits& units = {});

// A network file in nm: mesh::read_surface, then the coordinates times `units.factor` (`area`:
// the area the factor is computed from, in file units^2; 0: this file's own).
mesh::Surface read_scaled(const std::string& path, const MeshUnits& units, double area = 0);

// check_scale (studies/mesh_units.hpp) on a network read from `mesh`, and on its reference
// geometry if that was read from `reference_mesh` (non-empty).
void check_input_scale(const mesh::Topology& topology, const mesh::Points& x,
                       const mesh::Points& reference, const std::string& mesh,
                       const std::string& reference_mesh, const core::Parameters& params,
                       bool coarse_grained, const MeshUnits& units);

// Where a study's network comes from: a file, or the paper's construction (sphere_network) left
// on the sphere or mapped onto the biconcave Eq. 14 surface by equal areas. A scene's
// [network] table has the same names.
struct NetworkSpec {
  std::string mesh;  // a network file (.off or .ply); empty: generated
  // Or the network of an `erythro generate` scene (e.g. studies/scenes/fig3a.toml, the paper's
  // liquefied biconcave network), generated once and then taken from the cache.
  std::string generate_scene;
  std::string reference_mesh;       // with a file: the reference geometry [the file itself]
  int level = 6;                    // generated: icosahedron level before decimation
  int vertices = 28673;             // generated: vertices kept
  uint64_t seed = 1;                // generated: decimation seed
  std::string shape = "biconcave";  // generated: "sphere" or "biconcave"
  // Whether the parameters are coarse-grained to the network's mean link length
  // (Parameters::coarse_grained); unset: by needs_coarse_graining for generated networks (the
  // paper's construction and `generate_scene`), never for a file.
  std::optional<bool> coarse_grain;
  // With a file: its length unit and the scale check (network.mesh_units,
  // network.scale_to_area_um2, network.skip_scale_check).
  MeshUnits units;

  // The [network] keys of a scene over these defaults.
  static NetworkSpec from_scene(const Scene& scene, NetworkSpec defaults);
  bool generated() const { return mesh.empty() && generate_scene.empty(); }
  // What outputs record of the file's unit ({"mesh_units": "um"}); {} without a file.
  nlohmann::json units_json() const;
  // `j` with units_json() added.
  nlohmann::json with_units(nlohmann::json j) const;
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
// A study's start network given in memory (the Python module's Mesh or arrays) instead of the
// spec's file or construction: `name` is what messages and outputs call it. It passes the same
// scale check as a file.
struct GivenStart {
  StartNetwork network;
  std::string name = "mesh";
};
// `L0_nm`: the L0 of the parameters the study runs with, which needs_coarse_graining compares
// the network's mean link with (unless spec.coarse_grain says).
StartNetwork make_network(const NetworkSpec& spec, double L0_nm = core::Parameters{}.L0_nm);
// check_input_scale on a study's start network and its reference mesh, with the parameters the
// study runs with (coarse-grained if start.coarse_grain); nothing for a generated network, which
// erythro builds at the model's scale.
void check_input_scale(const NetworkSpec& spec, const StartNetwork& start,
                       const core::Parameters& params, const GivenStart* given = nullptr);

// A study's start and the parameters it runs with: the network built (or `given`), a generated
// network's reference per-link (stress-free where it starts) unless `reference_chosen`, the
// parameters coarse-grained to the network where the rule says, a file's scale checked.
struct StudyStart {
  StartNetwork network;
  core::Parameters parameters;
};
StudyStart study_start(const NetworkSpec& spec, core::Parameters params, bool reference_chosen,
                       const GivenStart* given = nullptr);
// The parameters with that reference rule applied (before coarse-graining): what a dry run shows.
core::Parameters with_start_reference(const NetworkSpec& spec, core::Parameters params,
                                      bool reference_chosen, bool given = false);

}  // namespace erythro::studies
