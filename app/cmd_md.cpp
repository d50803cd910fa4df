// erythro md [MESH] --out DIR [--scene FILE]: thermal CGMD of a network, the paper's path
// (Eq. 13): Gear predictor-corrector, fictitious mass 1e7 Da, Berendsen thermostat at 300 K
// with tau = 300 steps (minimizers/cgmd.hpp), optionally under the optical-tweezers load.
// Writes DIR/md.csv, md.json, final.ply and a checkpoint; --resume continues it.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "app/cli_params.hpp"
#include "app/commands.hpp"
#include "app/figures.hpp"
#include "base/atomic_file.hpp"
#include "base/error.hpp"
#include "studies/md.hpp"
#include "studies/md_check.hpp"
#include "studies/network.hpp"
#include "studies/relax.hpp"
#include "studies/scene.hpp"

namespace erythro::app {

Action add_md_command(CLI::App& app) {
  struct Options {
    StudyFlags study;
    std::string relax = "unloaded";
    double force = 0, residual = 1e-4;
    MdRunSettings run;
    bool resume = false, no_plot = false;
    std::map<std::string, CLI::Option*> opt;
    NetworkFlags network;
    ParameterFlags flags;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "md",
      "Thermal CGMD (paper Eq. 13): Gear predictor-corrector with a Berendsen thermostat, "
      "optionally under the tweezers load; writes DIR/md.csv, md.json, final.ply");
  o->network.add_to(*cmd);
  o->study.add_to(*cmd, "md", "studies/scenes/md.toml");
  auto& opt = o->opt;
  auto& c = o->run.cgmd;
  opt["steps"] = cmd->add_option("--steps", o->run.steps, "total time steps [10000]")
                     ->check(CLI::Range(int64_t{0}, int64_t{1} << 40));
  opt["temperature"] =
      cmd->add_option("--temperature", c.temperature_K,
                      "thermostat temperature T0 (K); 0: a damped run to a minimum [300]")
          ->check(CLI::NonNegativeNumber);
  opt["force"] = cmd->add_option("--tweezers-force", o->force,
                                 "total optical-tweezers force F (pN) on the 5% of vertices at "
                                 "largest and smallest x [0]")
                     ->check(CLI::NonNegativeNumber);
  opt["dt"] = cmd->add_option("--dt", c.dt_ns, "time step (ns) [from the stiffest mode]")
                  ->check(positive("--dt"));
  opt["omega_dt"] =
      cmd->add_option("--omega-dt", c.omega_dt, "time step rule: omega_max dt, at most 0.3 [0.1]")
          ->check(CLI::Range(1e-6, 0.3));
  opt["mass"] = cmd->add_option("--mass", c.mass_Da, "fictitious junction mass (Da) [1e7]")
                    ->check(positive("--mass"));
  opt["thermostat_steps"] =
      cmd->add_option("--thermostat-steps", c.thermostat_steps,
                      "Berendsen time constant in steps; 0: no thermostat (NVE) [300]")
          ->check(CLI::NonNegativeNumber);
  opt["initial_temperature"] =
      cmd->add_option("--initial-temperature", c.initial_temperature_K,
                      "temperature of the Maxwell-Boltzmann start velocities (K) [T0]")
          ->check(CLI::NonNegativeNumber);
  opt["velocity_seed"] = cmd->add_option("--velocity-seed", c.seed, "seed of the velocities [1]");
  opt["sample_every"] = cmd->add_option("--sample-every", o->run.sample_every,
                                        "steps between samples (rows of md.csv) [100]")
                            ->check(CLI::Range(1, 1 << 30));
  opt["checkpoint_every"] = cmd->add_option("--checkpoint-every", o->run.checkpoint_every,
                                            "steps between checkpoints [10000]")
                                ->check(CLI::Range(int64_t{1}, int64_t{1} << 40));
  opt["equilibration"] =
      cmd->add_option("--equilibration", o->run.equilibration_steps,
                      "samples from this step on are averaged [the second half of the run]")
          ->check(CLI::NonNegativeNumber);
  opt["relax"] =
      cmd->add_option("--relax", o->relax,
                      "start: none (the network as given), unloaded (Newton at F = 0 first, "
                      "the load then acts in MD) or loaded (Newton at the run's load: MD "
                      "samples about the quasi-static minimum) [unloaded]")
          ->check(CLI::IsMember({"none", "unloaded", "loaded"}));
  opt["residual"] = cmd->add_option("--residual", o->residual,
                                    "RMS force residual of that Newton relaxation (pN) [1e-4]")
                        ->check(positive("--residual"));
  cmd->add_flag("--resume", o->resume,
                "continue from DIR/md.checkpoint if it exists (same settings; --steps may grow)");
  cmd->add_flag("--no-plot", o->no_plot, "no PNG figure");
  o->flags.add_to(*cmd);
  return [o] {
    auto given = [&](const char* name) { return o->opt.at(name)->count() > 0; };
    const Scene scene = o->study.scene();
    const NetworkSpec spec = o->network.resolve(scene);
    MdRunSettings run;
    minimizers::CgmdSettings& c = run.cgmd;
    run.steps = scene.integer("md.steps").value_or(10000);
    c.temperature_K = scene.number("md.temperature_K").value_or(300);
    double force = scene.number("md.tweezers_force_pN").value_or(0);
    c.dt_ns = scene.number("md.dt_ns").value_or(0);
    c.omega_dt = scene.number("md.omega_dt").value_or(0.1);
    c.mass_Da = scene.number("md.mass_Da").value_or(1e7);
    c.thermostat_steps = scene.number("md.thermostat_steps").value_or(300);
    c.initial_temperature_K =
        scene.number("md.initial_temperature_K").value_or(std::numeric_limits<double>::quiet_NaN());
    c.seed = static_cast<uint64_t>(scene.integer("md.velocity_seed").value_or(1));
    run.sample_every = static_cast<int>(scene.integer("md.sample_every").value_or(100));
    run.checkpoint_every = scene.integer("md.checkpoint_every").value_or(10000);
    run.equilibration_steps = scene.integer("md.equilibration_steps").value_or(-1);
    std::string relax_mode = scene.string("md.relax").value_or("unloaded");
    double residual = scene.number("md.residual_pN").value_or(1e-4);
    bool plot = scene.boolean("md.plot").value_or(true);
    const minimizers::CgmdSettings& f = o->run.cgmd;
    if (given("steps")) run.steps = o->run.steps;
    if (given("temperature")) c.temperature_K = f.temperature_K;
    if (given("force")) force = o->force;
    if (given("dt")) c.dt_ns = f.dt_ns;
    if (given("omega_dt")) c.omega_dt = f.omega_dt;
    if (given("mass")) c.mass_Da = f.mass_Da;
    if (given("thermostat_steps")) c.thermostat_steps = f.thermostat_steps;
    if (given("initial_temperature")) c.initial_temperature_K = f.initial_temperature_K;
    if (given("velocity_seed")) c.seed = f.seed;
    if (given("sample_every")) run.sample_every = o->run.sample_every;
    if (given("checkpoint_every")) run.checkpoint_every = o->run.checkpoint_every;
    if (given("equilibration")) run.equilibration_steps = o->run.equilibration_steps;
    if (given("relax")) relax_mode = o->relax;
    if (given("residual")) residual = o->residual;
    if (o->no_plot) plot = false;
    if (run.steps < 0) throw Error(scene.where("md.steps", "md") + ": md.steps must be at least 0");
    if (run.sample_every < 1)
      throw Error(scene.where("md.sample_every", "md") + ": md.sample_every must be at least 1");
    if (run.checkpoint_every < 1)
      throw Error(scene.where("md.checkpoint_every", "md") +
                  ": md.checkpoint_every must be at least 1");
    if (!(force >= 0 && std::isfinite(force)))
      throw Error(scene.where("md.tweezers_force_pN", "md") +
                  ": md.tweezers_force_pN must be at least 0");
    if (!(c.omega_dt > 0 && c.omega_dt <= 0.3))
      throw Error(scene.where("md.omega_dt", "md") + ": md.omega_dt must be in (0, 0.3]");
    if (relax_mode != "none" && relax_mode != "unloaded" && relax_mode != "loaded")
      throw Error(scene.where("md.relax", "md") +
                  ": md.relax must be \"none\", \"unloaded\" or \"loaded\", not \"" + relax_mode +
                  "\"");
    core::Parameters params = o->flags.resolve(scene);
    const bool reference_chosen =
        o->flags.given("--reference") || scene.string("parameters.reference").has_value();
    scene.check_known();
    if (spec.generated() && !reference_chosen) params.reference = core::Reference::per_link;
    run.progress = !o->study.quiet;
    // What the run is: a resumed run must match it (the step count may differ).
    nlohmann::json fingerprint = {
        {"network", spec.describe()},
        {"parameters", to_json(params)},
        {"tweezers_force_pN", force},
        {"relax", relax_mode},
        {"relax_residual_pN", residual},
        {"temperature_K", c.temperature_K},
        {"thermostat_steps", c.thermostat_steps},
        {"initial_temperature_K",
         std::isnan(c.initial_temperature_K) ? c.temperature_K : c.initial_temperature_K},
        {"mass_Da", c.mass_Da},
        {"dt_ns", c.dt_ns},
        {"omega_dt", c.omega_dt},
        {"velocity_seed", c.seed},
        {"sample_every", run.sample_every}};
    fingerprint.update(spec.units_json());
    if (o->study.dry_run) {
      nlohmann::json j = fingerprint;
      j["study"] = "md";
      j["steps"] = run.steps;
      j["checkpoint_every"] = run.checkpoint_every;
      j["equilibration_steps"] = run.equilibration_steps;
      std::printf("%s\n", j.dump(2).c_str());
      return 0;
    }
    if (!o->study.quiet) std::fprintf(stderr, "md: %s\n", spec.describe().c_str());
    StartNetwork start = make_network(spec, params.L0_nm);
    if (start.coarse_grain) params = params.coarse_grained(start.mean_link_nm);
    check_input_scale(spec, start, params);
    // The loaded vertices: the 5% at each end along x of the network as given (as the stretch
    // study chooses them).
    const std::vector<core::PointLoad> loads =
        force > 0 ? core::tweezers_loads(start.surface.x, force) : std::vector<core::PointLoad>{};
    const core::Energy energy(start.surface.topology, params, start.reference, loads);
    if (!energy.evaluate(start.surface.x).feasible)
      throw Error(spec.describe() + ": the start is outside the energy's domain: " +
                  core::describe_infeasibility(energy, start.surface.x));
    std::filesystem::create_directories(o->study.out);
    // Relaxed on a resume too (deterministic, so the same start): a free cell's samples are
    // turned back onto it (studies/md.hpp).
    nlohmann::json relax_json;
    if (relax_mode != "none") {
      RelaxSettings rs;
      rs.tolerances.residual_rms_pN = residual;
      const core::Energy unloaded(start.surface.topology, params, start.reference);
      const minimizers::Report r =
          relax(relax_mode == "loaded" ? energy : unloaded, start.surface.x, rs);
      relax_json = report_json(r);
      if (!o->study.quiet)
        std::fprintf(stderr, "md: Newton relaxation (%s): %s, %d iterations, %.1f s\n",
                     relax_mode.c_str(), r.message.c_str(), r.iterations, r.wall_s);
      if (!minimizers::converged(r))
        throw Error("md: the Newton relaxation of the start did not converge: " + r.message);
    }
    const MdResult res = run_md(energy, start.surface, run, o->study.out, o->resume, fingerprint);
    nlohmann::json summary = res.summary;
    summary["vertices"] = start.surface.topology.num_vertices();
    summary["coarse_grained"] = start.coarse_grain;
    if (!relax_json.is_null()) summary["relaxation"] = relax_json;
    if (!scene.empty()) summary["scene"] = scene.path();
    write_atomically(o->study.out + "/md.json",
                     [&](std::ostream& os) { os << summary.dump(2) << '\n'; });
    if (plot) plot_figures("md", o->study.out);
    const auto& avg = summary["averages"];
    if (!o->study.quiet) {
      std::fprintf(stderr, "md: %lld steps of %.4g ns, %.1f s (%.0f steps/s); <T> = %.2f +- %.2f K",
                   static_cast<long long>(summary["steps"].get<int64_t>()),
                   summary["dt_ns"].get<double>(), summary["wall_s"].get<double>(),
                   summary["steps_per_s"].get<double>(), avg["temperature_K"]["mean"].get<double>(),
                   avg["temperature_K"]["error"].get<double>());
      if (!loads.empty())
        std::fprintf(stderr, ", <axial> = %.4f +- %.4f um, <transverse> = %.4f +- %.4f um",
                     avg["axial_um"]["mean"].get<double>(), avg["axial_um"]["error"].get<double>(),
                     avg["transverse_um"]["mean"].get<double>(),
                     avg["transverse_um"]["error"].get<double>());
      std::fprintf(stderr, "\nmd: wrote %s/md.csv, md.json, final.ply, md.checkpoint\n",
                   o->study.out.c_str());
    }
    if (res.interrupted) {
      std::fprintf(stderr, "md: interrupted at step %lld; --resume continues it\n",
                   static_cast<long long>(summary["steps"].get<int64_t>()));
      return 130;
    }
    if (!res.failure.empty()) {
      std::fprintf(stderr, "erythro: md stopped: %s\n", res.failure.c_str());
      return 4;
    }
    return 0;
  };
}

// erythro md-check --out DIR [--scene FILE]: CGMD against Newton on the tweezers stretch
// (studies/md_check.hpp). Its default network is the coarse-grained 1,793-vertex one, where the
// thermal runs take minutes.
Action add_md_check_command(CLI::App& app) {
  struct Options {
    StudyFlags study;
    std::vector<double> forces;
    int64_t thermal_steps = 0;
    bool no_plot = false;
    std::map<std::string, CLI::Option*> opt;
    NetworkFlags network;
    ParameterFlags flags;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "md-check",
      "Cross-validation of CGMD against Newton on the tweezers stretch: damped CGMD and FIRE "
      "against the Newton minimum, thermal averages at 300 K against the quasi-static "
      "diameters; writes DIR/md_check.csv, md_check.json, md_check.png");
  o->network.add_to(*cmd);
  o->study.add_to(*cmd, "md-check", "studies/scenes/md_check.toml");
  o->opt["forces"] =
      cmd->add_option("--forces", o->forces, "total forces (pN), comma-separated [0,50,100,200]")
          ->delimiter(',');
  o->opt["thermal_steps"] =
      cmd->add_option("--thermal-steps", o->thermal_steps, "steps of each 300 K run [200000]")
          ->check(CLI::Range(int64_t{1}, int64_t{1} << 40));
  cmd->add_flag("--no-plot", o->no_plot, "no PNG figure");
  o->flags.add_to(*cmd);
  return [o] {
    const Scene scene = o->study.scene();
    NetworkSpec defaults;
    defaults.level = 4;
    defaults.vertices = 1793;
    const NetworkSpec spec = o->network.resolve(scene, defaults);
    MdCheckSettings s;
    s.forces_pN = scene.numbers("md_check.forces_pN").value_or(s.forces_pN);
    s.newton_residual_pN = scene.number("md_check.newton_residual_pN").value_or(1e-6);
    s.accuracy = scene.number("md_check.accuracy").value_or(1e-3);
    s.damped_residual_pN = scene.number("md_check.damped_residual_pN").value_or(1e-5);
    s.damped_max_steps = scene.integer("md_check.damped_max_steps").value_or(400000);
    s.thermal_steps = scene.integer("md_check.thermal_steps").value_or(200000);
    std::optional<int64_t> equilibration = scene.integer("md_check.equilibration_steps");
    s.sample_every = static_cast<int>(scene.integer("md_check.sample_every").value_or(100));
    auto& c = s.cgmd;
    c.temperature_K = scene.number("md_check.temperature_K").value_or(300);
    c.thermostat_steps = scene.number("md_check.thermostat_steps").value_or(300);
    c.mass_Da = scene.number("md_check.mass_Da").value_or(1e7);
    c.omega_dt = scene.number("md_check.omega_dt").value_or(0.1);
    c.dt_ns = scene.number("md_check.dt_ns").value_or(0);
    c.seed = static_cast<uint64_t>(scene.integer("md_check.velocity_seed").value_or(1));
    const std::string thermal_start = scene.string("md_check.thermal_start").value_or("unloaded");
    bool plot = scene.boolean("md_check.plot").value_or(true);
    if (o->opt.at("forces")->count() > 0) s.forces_pN = o->forces;
    if (o->opt.at("thermal_steps")->count() > 0) s.thermal_steps = o->thermal_steps;
    if (o->no_plot) plot = false;
    s.equilibration_steps = equilibration.value_or(s.thermal_steps / 4);
    if (thermal_start != "unloaded" && thermal_start != "loaded")
      throw Error((scene.empty() ? std::string("md-check") : scene.path()) +
                  ": md_check.thermal_start must be \"unloaded\" or \"loaded\", not \"" +
                  thermal_start + "\"");
    s.thermal_from_newton = thermal_start == "loaded";
    const std::string where = scene.empty() ? std::string("md-check") : scene.path();
    for (double F : s.forces_pN)
      if (!(F >= 0 && std::isfinite(F)))
        throw Error(scene.where("md_check.forces_pN", "md-check") +
                    ": md_check.forces_pN must be at least 0");
    if (s.forces_pN.empty())
      throw Error(scene.where("md_check.forces_pN", "md-check") + ": md_check.forces_pN is empty");
    if (!(s.accuracy > 0 && s.accuracy < 1))
      throw Error(scene.where("md_check.accuracy", "md-check") +
                  ": md_check.accuracy must be in (0, 1)");
    if (!(s.newton_residual_pN > 0 && s.damped_residual_pN > 0))
      throw Error(where + ": md_check residuals must be positive");
    if (s.thermal_steps < 1 || s.damped_max_steps < 1 || s.sample_every < 1 ||
        s.equilibration_steps < 0 || s.equilibration_steps >= s.thermal_steps)
      throw Error(where +
                  ": md_check step counts must be positive, with equilibration_steps "
                  "below thermal_steps");
    if (!(c.omega_dt > 0 && c.omega_dt <= 0.3))
      throw Error(scene.where("md_check.omega_dt", "md-check") +
                  ": md_check.omega_dt must be in (0, 0.3]");
    if (!(c.mass_Da > 0) || !(c.temperature_K >= 0) || !(c.dt_ns >= 0) ||
        !(c.thermostat_steps == 0 || c.thermostat_steps >= 1))
      throw Error(where +
                  ": md_check: mass_Da must be positive, temperature_K and dt_ns at least "
                  "0, thermostat_steps 0 or at least 1");
    core::Parameters params = o->flags.resolve(scene);
    const bool reference_chosen =
        o->flags.given("--reference") || scene.string("parameters.reference").has_value();
    scene.check_known();
    if (spec.generated() && !reference_chosen) params.reference = core::Reference::per_link;
    s.progress = !o->study.quiet;
    nlohmann::json settings = {{"network", spec.describe()},
                               {"parameters", to_json(params)},
                               {"forces_pN", s.forces_pN},
                               {"newton_residual_pN", s.newton_residual_pN},
                               {"accuracy", s.accuracy},
                               {"damped_residual_pN", s.damped_residual_pN},
                               {"damped_max_steps", s.damped_max_steps},
                               {"thermal_steps", s.thermal_steps},
                               {"equilibration_steps", s.equilibration_steps},
                               {"thermal_start", thermal_start},
                               {"sample_every", s.sample_every},
                               {"temperature_K", c.temperature_K},
                               {"thermostat_steps", c.thermostat_steps},
                               {"mass_Da", c.mass_Da},
                               {"omega_dt", c.omega_dt},
                               {"dt_ns", c.dt_ns},
                               {"velocity_seed", c.seed}};
    settings.update(spec.units_json());
    if (o->study.dry_run) {
      settings["study"] = "md-check";
      std::printf("%s\n", settings.dump(2).c_str());
      return 0;
    }
    if (!o->study.quiet) std::fprintf(stderr, "md-check: %s\n", spec.describe().c_str());
    StartNetwork start = make_network(spec, params.L0_nm);
    if (start.coarse_grain) params = params.coarse_grained(start.mean_link_nm);
    check_input_scale(spec, start, params);
    nlohmann::json j = md_check(start.surface, start.reference, params, s, o->study.out);
    j["settings"] = settings;
    j["coarse_grained"] = start.coarse_grain;
    if (!scene.empty()) j["scene"] = scene.path();
    write_atomically(o->study.out + "/md_check.json",
                     [&](std::ostream& os) { os << j.dump(2) << '\n'; });
    if (!o->study.quiet)
      std::fprintf(stderr, "md-check: wrote %s/md_check.csv and md_check.json\n",
                   o->study.out.c_str());
    if (plot) plot_figures("md-check", o->study.out);
    return 0;
  };
}

}  // namespace erythro::app
