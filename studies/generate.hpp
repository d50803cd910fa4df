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
// One settings table (generate_settings(), keys qualified by their scene table: "start.from")
// drives the scene reader, the flags, the --dry-run JSON, the cache key, the Python keywords
// (start_from) and docs/cli.md's key table.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mesh/liquefy.hpp"
#include "studies/mesh_units.hpp"
#include "studies/scene.hpp"
#include "studies/settings.hpp"

namespace erythro::studies {

// The scene's keys as given (docs/cli.md, `erythro generate`); GenerateStudy resolves the
// defaults that depend on other keys (name, sigma_nm, surface.mesh).
struct GenerateSettings {
  std::string name;  // the network's name in outputs and the cache; empty: the scene file's
  // [start]
  std::string start = "icosahedron";  // icosahedron | network | mesh
  int icosahedron_level = 6;
  std::string start_network;  // start = "network": a generate scene file
  std::string start_mesh;     // start = "mesh": a mesh file
  int delete_count = 0;
  uint64_t seed = 1;
  // [liquid]
  std::string potential = "lennard_jones";  // or stillinger_weber (lj, sw)
  // The liquid's lattice constant a0 (sigma follows); 0: from the start network's density,
  // a0 = sqrt(2 A / (sqrt(3) N)), for re-liquefying a network of any size.
  double lattice_constant_nm = 75;
  double lj_cutoff_sigma = mesh::LiquidPotential{}.lj_cutoff;
  // 0: the Lennard-Jones sigma of lattice_constant_nm, for both liquids (the paper takes the
  // Stillinger-Weber sigma "identical to that of the Lennard-Jones potential").
  double sigma_nm = 0;
  double sw_lambda = mesh::LiquidPotential{}.sw_lambda;
  double sw_theta0_deg = mesh::LiquidPotential{}.sw_theta0_deg;
  // [surface]
  std::string shape = "sphere";  // sphere | morph | mesh
  double radius_start_nm = 3980, radius_end_nm = 3270;
  double morph_start = 0, morph_end = 1;
  std::string surface_mesh;  // shape = "mesh"; empty: the start mesh
  // [schedule] (mesh::LiquefySchedule's fields and defaults)
  int64_t transform_steps = mesh::LiquefySchedule{}.transform_steps;
  double kT_start = mesh::LiquefySchedule{}.kT_start;
  double kT_step = mesh::LiquefySchedule{}.kT_step;
  double kT_max = mesh::LiquefySchedule{}.kT_max;
  int64_t stage_steps = mesh::LiquefySchedule{}.stage_steps;
  double melt_slope = mesh::LiquefySchedule{}.melt_slope;
  double melt_msd_a0sq = mesh::LiquefySchedule{}.melt_msd_a0sq;
  bool detect_melting = mesh::LiquefySchedule{}.detect_melting;
  double hold_factor = mesh::LiquefySchedule{}.hold_factor;
  int64_t equilibrate_steps = mesh::LiquefySchedule{}.equilibrate_steps;
  double dt_tau = mesh::LangevinSettings{}.dt;
  double friction_per_tau = mesh::LangevinSettings{}.friction;
  int flip_every = mesh::LiquefySchedule{}.flip_every;
  double quench_tolerance = mesh::QuenchSettings{}.force_tolerance;
  int64_t quench_max_steps = mesh::QuenchSettings{}.max_steps;
  double quench_energy_tolerance = mesh::QuenchSettings{}.energy_tolerance;
  // [statistics]
  double r_c_nm = 103;  // 0: 103/75 of the lattice constant
  // The paper's published percentages by degree (index = degree), to compare with; optional.
  std::vector<double> paper_degree_percent;
  bool plot = true;  // the render (the program draws it; the study writes data only)

  // Re-liquefaction of the network in `mesh` (the --mesh flag) on its own shape: the start and
  // the surface.
  void reliquefy(const std::string& mesh);
  bool reads_mesh() const { return start == "mesh" || shape == "mesh"; }
  // The final analytic surface (sphere or morph), for the area, volume and distance reports.
  bool analytic() const { return shape != "mesh"; }
  mesh::Eq14Surface final_surface() const;
};
const std::vector<Setting<GenerateSettings>>& generate_settings();

// Everything a generate run is: the settings, the unit of its mesh files (start.mesh_units,
// start.scale_to_area_um2, start.skip_scale_check; start.mesh and surface.mesh each scaled on
// its own with a scale-to-area) and the scene it came from.
struct GenerateStudy {
  GenerateSettings settings;
  MeshUnits units;
  std::string scene;  // for messages and the default name; empty: none

  // The scene's keys (study = "generate") over the defaults; `mesh`, if given, re-liquefies that
  // network (GenerateSettings::reliquefy). Throws erythro::Error naming the scene's line.
  static GenerateStudy from_scene(const Scene& scene, const std::string& mesh = "");
  // Every setting resolved (--dry-run, stats.json's "settings"); throws erythro::Error for
  // settings that contradict each other, naming the scene.
  nlohmann::json to_json() const;
};

// The cache entry of a study's network (ERYTHRO_CACHE_DIR, else $XDG_CACHE_HOME/erythro, else
// ~/.cache/erythro): named after the network, keyed by a hash of every resolved setting that
// determines it (a changed setting is a different network).
std::string network_cache_file(const GenerateStudy& study);

// The network a study makes: generated, or read back from the cache where an earlier run with
// the same resolved settings left it. Used for scenes that start from another scene's network.
mesh::Surface cached_network(const GenerateStudy& study, bool progress);

struct GenerateResult {
  nlohmann::json stats;  // stats.json
  mesh::Surface network;
};

// Runs the generator (progress lines on stderr) and writes DIR/network.{ply,off,vtp},
// links.vtp, vertices.csv, rdf.csv, log.csv and stats.json; stores the network in the cache.
// Throws erythro::Error for bad settings or a liquid that never melts below schedule.kT_max.
GenerateResult run_generate(const GenerateStudy& study, const std::string& out_dir, bool progress);

}  // namespace erythro::studies
