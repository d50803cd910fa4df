// erythro relax MESH --out DIR: the equilibrium shape of a network under Eq. 1 (and optional
// tweezers load), by Newton (CHOLMOD) or L-BFGS (NLopt).
#include <filesystem>
#include <iostream>

#include "app/cli_params.hpp"
#include "app/commands.hpp"
#include "core/energy.hpp"
#include "mesh/atomic_file.hpp"
#include "mesh/error.hpp"
#include "mesh/io.hpp"
#include "studies/network.hpp"
#include "studies/relax.hpp"

namespace erythro::app {

Action add_relax_command(CLI::App& app) {
  struct Options {
    std::string mesh, reference_mesh, out, solver = "newton", newton = "trust-region";
    double tweezers_force = 0;
    RelaxSettings settings;
    bool quiet = false;
    ParameterFlags flags;
    MeshUnitFlags units;
    StoppingFlags stopping;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "relax",
      "Relax a network to its equilibrium shape (Newton or L-BFGS); writes the relaxed "
      "mesh and DIR/summary.json");
  cmd->add_option("mesh", o->mesh, "network file (.off, .ply, .obj, .stl, .vtk or .vtp)")
      ->required();
  o->units.add_to(*cmd);
  cmd->add_option("--out", o->out, "output directory")->required();
  cmd->add_option("--solver", o->solver,
                  "newton (CHOLMOD), lbfgs (NLopt), fire (damped MD) or cgmd (the paper's damped "
                  "CGMD, T0 = 0) [newton]")
      ->check(CLI::IsMember(solver_names()));
  cmd->add_option("--newton", o->newton,
                  "Newton's globalization: trust-region (Steihaug-Toint CG) or "
                  "levenberg-marquardt (line search) [trust-region]")
      ->check(CLI::IsMember({"trust-region", "levenberg-marquardt"}));
  add_network_input_options(*cmd, o->reference_mesh, o->tweezers_force);
  auto& tol = o->settings.tolerances;
  o->stopping.add_to(*cmd);
  cmd->add_option("--residual-max", tol.residual_max_pN,
                  "... and the largest vertex force at most this (pN) [no limit]")
      ->check(positive("--residual-max"));
  cmd->add_option("--energy-rel", tol.energy_rel,
                  "also stop when an iteration changes the energy by at most this, relative [0: "
                  "off]")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-iterations", tol.max_iterations,
                  "iteration limit (energy evaluations for lbfgs) [10000]")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--time-limit", tol.max_wall_s, "wall-time limit (s) [none]")
      ->check(positive("--time-limit"));
  cmd->add_option("--lbfgs-memory", o->settings.lbfgs_memory, "L-BFGS correction pairs kept [10]")
      ->check(CLI::Range(1, 1000));
  cmd->add_flag("--quiet", o->quiet, "no progress lines on stderr");
  o->flags.add_to(*cmd);
  return [o] {
    const core::Parameters params = o->flags.resolve();
    const MeshUnits units = o->units.apply();
    NetworkInput in = read_network(o->mesh, o->reference_mesh, o->tweezers_force, units);
    mesh::Surface& s = in.surface;
    check_input_scale(s.topology, s.x, in.reference, o->mesh, o->reference_mesh, params, false,
                      units);
    const core::Energy energy(s.topology, params, in.reference, std::move(in.loads));
    if (!energy.evaluate(s.x).feasible)
      throw Error(o->mesh + ": the start is outside the energy's domain: " +
                  core::describe_infeasibility(energy, s.x));
    std::filesystem::create_directories(o->out);
    RelaxSettings settings = o->settings;
    const Stopping stopping = o->stopping.resolve(Scene(), "");
    stopping.apply_to(settings);
    settings.solver = solver_from_string(o->solver);
    if (o->newton == "levenberg-marquardt")
      settings.globalization = minimizers::Globalization::levenberg_marquardt;
    if (!o->quiet) settings.log = &std::cerr;
    const minimizers::Report r = relax(energy, s.x, settings);
    nlohmann::json j = relax_summary(energy, s.x, r);
    j["mesh"] = o->mesh;
    j["stopping"] = stopping.to_json();
    j.update(units.to_json());
    const std::string dir = o->out + "/";
    mesh::write_ply(dir + "relaxed.ply", s);
    mesh::Points g;
    energy.evaluate(s.x, &g);
    const mesh::Points force = -g;
    mesh::write_vtp(dir + "relaxed.vtp", s,
                    {{"force_pN", 3, {force.data(), force.data() + force.size()}}});
    write_atomically(dir + "summary.json", [&](std::ostream& os) { os << j.dump(2) << '\n'; });
    std::cerr << r.solver << ": " << r.message << " after " << r.iterations << " iterations, "
              << r.wall_s << " s; minimum " << minimizers::to_string(r.minimum) << " ("
              << r.minimum_note << "); wrote " << dir << "relaxed.ply, relaxed.vtp, summary.json\n";
    if (j["self_intersecting"].get<bool>()) {
      // Converged or not, a shape that passes through itself is no cell: say so, and exit 4.
      std::cerr << "relax: the relaxed shape is not a cell: "
                << j["self_intersection"].get<std::string>() << "\n";
      return 4;
    }
    // 4: ran, but did not end at a verified minimum (not converged, a saddle, or unverified).
    if (!minimizers::converged(r))
      std::cerr << "relax: no verified minimum: " << r.message
                << (r.minimum_note.empty() ? "" : " (" + r.minimum_note + ")") << "\n";
    return minimizers::converged(r) ? 0 : 4;
  };
}

}  // namespace erythro::app
