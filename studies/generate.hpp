#pragma once
// erythro generate: the paper's liquefied random networks (Figs. 2-3) from a scene file, and
// the re-liquefaction of a network on any closed triangulated shape (beyond the paper).
//
//   [start]      where the particles come from: the icosahedron network with random deletions,
//                the network of another generate scene (cached), or a mesh file
//   [liquid]     Lennard-Jones or Stillinger-Weber, and their constants
//   [surface]    sphere (radius schedule), morph (Eq. 14 sphere -> biconcave) or mesh
//   [schedule]   heating, melting criterion, equilibration, quench, flips
//   [statistics] R_C of the link rule
// docs/studies.md lists every key with its default.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mesh/liquefy.hpp"
#include "studies/mesh_units.hpp"
#include "studies/scene.hpp"

namespace erythro::studies {

struct GenerateSettings {
  std::string scene_path;  // for messages and the cache key
  std::string name = "network";
  // [start]
  std::string start = "icosahedron";  // icosahedron | network | mesh
  int icosahedron_level = 6;
  std::string start_network;  // start = "network": a generate scene file
  std::string start_mesh;     // start = "mesh": a mesh file
  // The mesh files' unit (start.mesh_units, start.scale_to_area_um2, start.skip_scale_check; for
  // start.mesh and surface.mesh, each scaled on its own with a scale-to-area).
  MeshUnits mesh_units;
  int delete_count = 0;
  uint64_t seed = 1;
  // [liquid]
  mesh::LiquidPotential potential;
  // The liquid's lattice constant a0 (sigma follows); 0: from the start network's density,
  // a0 = sqrt(2 A / (sqrt(3) N)), for re-liquefying a network of any size.
  double lattice_constant_nm = 75;
  // [surface]
  std::string shape = "sphere";  // sphere | morph | mesh
  double radius_start_nm = 3980, radius_end_nm = 3270;
  double morph_start = 0, morph_end = 1;
  std::string surface_mesh;  // shape = "mesh" [the start mesh]
  // [schedule]
  mesh::LiquefySchedule schedule;
  // [statistics]
  double r_c_nm = 103;
  // The paper's published percentages by degree (index = degree), to compare with; optional.
  std::vector<double> paper_degree_percent;

  // `mesh` (the --mesh flag), if given, is the start and the surface: re-liquefaction of that
  // network on its own shape.
  static GenerateSettings from_scene(const Scene& scene, const std::string& mesh = "");
  bool reads_mesh() const { return start == "mesh" || shape == "mesh"; }
  nlohmann::json to_json() const;
  // The final analytic surface (sphere or morph), for the area, volume and distance reports.
  bool analytic() const { return shape != "mesh"; }
  mesh::Eq14Surface final_surface() const;
};

// The network a scene makes: generated, or read back from the cache (ERYTHRO_CACHE_DIR, else
// $XDG_CACHE_HOME/erythro, else ~/.cache/erythro) where an earlier run with the same resolved
// settings left it. Used for scenes that start from another scene's network.
mesh::Surface cached_network(const GenerateSettings& settings, bool progress);

// Runs the generator and writes DIR/network.{ply,off,vtp}, links.vtp, vertices.csv, rdf.csv,
// log.csv and stats.json; returns stats.json's content.
nlohmann::json run_generate(const GenerateSettings& settings, const std::string& out_dir,
                            bool progress);

}  // namespace erythro::studies
