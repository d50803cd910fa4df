// erythro relax MESH --out DIR: the equilibrium shape of a network under Eq. 1 (and optional
// tweezers load), by Newton (CHOLMOD) or L-BFGS (NLopt).
#include <filesystem>
#include <iostream>

#include "app/cli_params.hpp"
#include "app/commands.hpp"
#include "app/settings_flags.hpp"
#include "base/atomic_file.hpp"
#include "base/error.hpp"
#include "core/energy.hpp"
#include "mesh/io.hpp"
#include "studies/network.hpp"
#include "studies/relax.hpp"
#include "studies/relax_study.hpp"

namespace erythro::app {

Action add_relax_command(CLI::App& app) {
  struct Options {
    RelaxStudy study;
    std::string out;
    bool quiet = false;
    ParameterFlags flags;
    MeshUnitFlags units;
    StoppingFlags stopping;
    SettingFlags<RelaxRunSettings> settings{relax_run_settings()};
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "relax",
      "Relax a network to its equilibrium shape (Newton or L-BFGS); writes the relaxed "
      "mesh and DIR/summary.json");
  cmd->add_option("mesh", o->study.mesh, "network file (.off, .ply, .obj, .stl, .vtk or .vtp)")
      ->required();
  o->units.add_to(*cmd);
  cmd->add_option("--out", o->out, "output directory")->required();
  add_reference_mesh_option(*cmd, o->study.reference_mesh);
  o->settings.add_to(*cmd);
  o->stopping.add_to(*cmd);
  cmd->add_flag("--quiet", o->quiet, "no progress lines on stderr");
  o->flags.add_to(*cmd);
  return [o] {
    RelaxStudy study = o->study;
    study.parameters = o->flags.resolve();
    study.units = o->units.apply();
    o->settings.apply(study.settings);
    study.stopping = o->stopping.resolve(Scene(), "");
    const RelaxOutcome r = run_relax(study, o->out, o->quiet);
    const minimizers::Report& rep = r.report;
    std::cerr << rep.solver << ": " << rep.message << " after " << rep.iterations << " iterations, "
              << rep.wall_s << " s; minimum " << minimizers::to_string(rep.minimum) << " ("
              << rep.minimum_note << "); wrote " << o->out
              << "/relaxed.ply, relaxed.vtp, summary.json\n";
    if (r.self_intersecting) {
      // Converged or not, a shape that passes through itself is no cell: say so, and exit 4.
      std::cerr << "relax: the relaxed shape is not a cell: "
                << r.summary["self_intersection"].get<std::string>() << "\n";
      return 4;
    }
    // 4: ran, but did not end at a verified minimum (not converged, a saddle, or unverified).
    if (!minimizers::converged(rep))
      std::cerr << "relax: no verified minimum: " << rep.message
                << (rep.minimum_note.empty() ? "" : " (" + rep.minimum_note + ")") << "\n";
    return minimizers::converged(rep) ? 0 : 4;
  };
}

}  // namespace erythro::app
