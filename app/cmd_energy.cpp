// erythro energy MESH [params]: the energy of a network by term, as one JSON object.
#include <iostream>

#include "app/cli_params.hpp"
#include "app/commands.hpp"
#include "base/atomic_file.hpp"
#include "core/energy.hpp"
#include "mesh/io.hpp"
#include "studies/network.hpp"
#include "studies/report.hpp"

namespace erythro::app {

Action add_energy_command(CLI::App& app) {
  struct Options {
    std::string mesh, reference_mesh, out;
    double tweezers_force = 0;
    int threads = 0;
    ParameterFlags flags;
    MeshUnitFlags units;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "energy", "Evaluate the energy of a network (Eq. 1) by term; prints one JSON object");
  cmd->add_option("mesh", o->mesh, "network file (.off, .ply, .obj, .stl, .vtk or .vtp)")
      ->required();
  add_network_input_options(*cmd, o->reference_mesh, o->tweezers_force);
  o->units.add_to(*cmd);
  cmd->add_option("--threads", o->threads,
                  "threads for the energy loops (networks above 2000 vertices) [OpenMP's maximum, "
                  "at most 4]")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--out", o->out, "also write the JSON to this file (atomically)");
  o->flags.add_to(*cmd);
  return [o] {
    const core::Parameters params = o->flags.resolve();
    const MeshUnits units = o->units.apply();
    NetworkInput in = read_network(o->mesh, o->reference_mesh, o->tweezers_force, units);
    const mesh::Surface& s = in.surface;
    check_input_scale(s.topology, s.x, in.reference, o->mesh, o->reference_mesh, params, false,
                      units);
    core::Energy energy(s.topology, params, in.reference, std::move(in.loads));
    if (o->threads > 0) energy.set_threads(o->threads);
    nlohmann::json j = energy_report(energy, s.x);
    j["mesh"] = o->mesh;
    j.update(units.to_json());
    const std::string text = j.dump(2);
    // The file first: if it cannot be written, the run fails without printing a result.
    if (!o->out.empty()) write_atomically(o->out, [&](std::ostream& os) { os << text << '\n'; });
    std::cout << text << '\n';
    return 0;
  };
}

}  // namespace erythro::app
