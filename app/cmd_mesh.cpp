// erythro mesh: write icosphere networks, decimated networks and Eq. 14 surfaces.
#include <iostream>

#include "app/cli_params.hpp"
#include "app/commands.hpp"
#include "mesh/generators.hpp"
#include "mesh/io.hpp"
#include "studies/report.hpp"

namespace erythro::app {

Action add_mesh_command(CLI::App& app) {
  struct Options {
    int level = 6, remove = 0;
    uint64_t seed = 1;
    std::string surface = "sphere", out;
    double morph_t = 0.5, radius = 0;
    bool locality = true;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd =
      app.add_subcommand("mesh",
                         "Generate a network: icosahedron subdivision, optional random decimation, "
                         "projection onto an Eq. 14 surface");
  cmd->add_option("--level", o->level, "icosahedron subdivision level L: 10*4^L+2 vertices [6]")
      ->check(CLI::Range(0, 9));
  cmd->add_option("--delete", o->remove,
                  "delete this many vertices at random and retriangulate (paper: 12289) [0]")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", o->seed, "seed of the random decimation [1]");
  cmd->add_option("--surface", o->surface,
                  "sphere (Eq. 14, R = 3.27 um), biconcave (Evans-Skalak) or morph [sphere]")
      ->check(CLI::IsMember({"sphere", "biconcave", "morph"}));
  cmd->add_option("--morph-t", o->morph_t,
                  "with --surface morph: position on the linear sphere-to-biconcave schedule [0.5]")
      ->check(CLI::Range(0.0, 1.0));
  CLI::Option* radius =
      cmd->add_option("--radius", o->radius,
                      "with --surface sphere: radius in nm instead of the paper's 3270 nm")
          ->check(positive("nm"));
  cmd->add_flag("!--no-reorder", o->locality, "keep the generator's vertex numbering");
  cmd->add_option("--out", o->out, "output file: .off, .ply, .obj, .stl, .vtk or .vtp")->required();
  return [o, radius] {
    using mesh::Eq14Surface;
    if (radius->count() > 0 && o->surface != "sphere")
      throw Error("--radius applies only to --surface sphere");
    mesh::Surface s =
        mesh::icosphere(o->level, o->radius > 0 ? o->radius : Eq14Surface::sphere().R);
    if (o->remove > 0) s = mesh::decimate(s, o->remove, o->seed);
    if (o->surface == "biconcave") s = mesh::project_onto(s, Eq14Surface::biconcave());
    if (o->surface == "morph") s = mesh::project_onto(s, Eq14Surface::morph(o->morph_t));
    if (o->locality) s = mesh::reorder_for_locality(s);
    mesh::write_surface(o->out, s);
    const nlohmann::json j = {{"out", o->out},
                              {"counts", counts_json(s.topology)},
                              {"area_nm2", mesh::total_area(s.topology, s.x)},
                              {"volume_nm3", mesh::enclosed_volume(s.topology, s.x)},
                              {"degree_histogram", degree_histogram_json(s.topology)}};
    std::cout << j.dump(2) << '\n';
    return 0;
  };
}

}  // namespace erythro::app
