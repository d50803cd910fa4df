// erythro stretch [MESH] --out DIR [--scene FILE]: the optical-tweezers force ramp of the paper
// (Figs. 6-8), solved quasi-statically at each load step. Without MESH or a scene it runs on the
// default network: the paper's 28,673-vertex network (seeded) mapped onto the biconcave Eq. 14
// surface, stress-free there (per-link reference, the liquefied network's state), relaxed at
// F = 0 to its Fig. 4 b shape. With two bending models (Fig. 7) it runs the ramp once per
// model and compares the shapes at the snapshot forces.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "mesh/atomic_file.hpp"
#include "mesh/error.hpp"
#include "studies/checkpoint.hpp"
#include "studies/cli_params.hpp"
#include "studies/commands.hpp"
#include "studies/experiment.hpp"
#include "studies/figures.hpp"
#include "studies/interrupt.hpp"
#include "studies/network.hpp"
#include "studies/scene.hpp"
#include "studies/tweezers.hpp"

namespace erythro::studies {

Action add_stretch_command(CLI::App& app) {
  struct Options {
    std::string mesh, reference_mesh, out, scene, solver = "newton", experiment, shape;
    double force_max = 200;
    int steps = 10, level = 6, vertices = 28673;
    uint64_t seed = 1;
    std::vector<double> snapshots;
    std::vector<std::string> bending_models;
    bool quiet = false, no_plot = false, dry_run = false, resume = false;
    std::map<std::string, CLI::Option*> opt;
    ParameterFlags flags;
    MeshUnitFlags units;
    StoppingFlags stopping;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "stretch",
      "Optical-tweezers force ramp (paper Figs. 6-8): quasi-static equilibrium at each load "
      "step; writes DIR/tweezers.csv, tweezers.json and tweezers.png");
  auto& opt = o->opt;
  opt["mesh"] = cmd->add_option("mesh", o->mesh,
                                "network file (.off, .ply, .obj, .stl, .vtk or .vtp), the unloaded "
                                "cell [the default network: the paper's, on the biconcave "
                                "surface]");
  o->units.add_to(*cmd);
  cmd->add_option("--out", o->out, "output directory")->required();
  cmd->add_option("--scene", o->scene,
                  "scene file (TOML, e.g. studies/scenes/fig8.toml); flags override it");
  opt["force"] = cmd->add_option("--force-max", o->force_max, "largest total force F (pN) [200]")
                     ->check(positive("--force-max"));
  opt["steps"] = cmd->add_option("--steps", o->steps, "load steps after F = 0, evenly spaced [10]")
                     ->check(CLI::Range(1, 100000));
  opt["snapshots"] =
      cmd->add_option("--snapshots", o->snapshots,
                      "forces (pN) at which to write DIR/stretch_<F>pN.vtp and cross sections, "
                      "comma-separated [none]")
          ->delimiter(',');
  opt["solver"] = cmd->add_option("--solver", o->solver, "newton, lbfgs, fire or cgmd [newton]")
                      ->check(CLI::IsMember(solver_names()));
  o->stopping.add_to(*cmd);
  opt["reference_mesh"] = cmd->add_option("--reference-mesh", o->reference_mesh,
                                          "geometry that sets the desired area and volume and "
                                          "the per-link reference [the mesh itself]");
  opt["experiment"] = cmd->add_option(
      "--experiment", o->experiment,
      "tweezers data to compare with (CSV: force_pN, axial_um, axial_err_um, transverse_um, "
      "transverse_err_um; e.g. studies/data/mills2004_tweezers.csv); writes "
      "DIR/experiment.csv [none]");
  opt["level"] = cmd->add_option("--level", o->level,
                                 "default network: icosahedron level before decimation [6]")
                     ->check(CLI::Range(1, 8));
  opt["vertices"] = cmd->add_option("--vertices", o->vertices,
                                    "default network: vertices kept [28673, the paper's]")
                        ->check(CLI::PositiveNumber);
  opt["seed"] = cmd->add_option("--seed", o->seed, "default network: decimation seed [1]");
  opt["shape"] =
      cmd->add_option("--shape", o->shape, "default network: sphere or biconcave [biconcave]")
          ->check(CLI::IsMember({"sphere", "biconcave"}));
  opt["bending_models"] =
      cmd->add_option("--bending-models", o->bending_models,
                      "run the ramp once per bending model and compare them at the snapshot "
                      "forces (paper Fig. 7), e.g. eq4,eq15 [the --bending model]")
          ->delimiter(',')
          ->check(CLI::IsMember({"eq4", "eq15"}));
  cmd->add_flag("--resume", o->resume,
                "continue an interrupted ramp from DIR/tweezers.checkpoint if it exists (same "
                "settings)");
  cmd->add_flag("--no-plot", o->no_plot, "no PNG figures");
  cmd->add_flag("--dry-run", o->dry_run,
                "check the scene and flags, print the resolved settings as JSON, run nothing");
  cmd->add_flag("--quiet", o->quiet, "no progress lines on stderr");
  o->flags.add_to(*cmd);
  return [o] {
    auto given = [&](const char* name) { return o->opt.at(name)->count() > 0; };
    const Scene scene = o->scene.empty() ? Scene() : Scene::read(o->scene);
    scene.expect_study("stretch");
    // The network: the scene's [network], then the flags.
    NetworkSpec spec = NetworkSpec::from_scene(scene, {});
    if (given("mesh")) spec.mesh = o->mesh;
    if (given("reference_mesh")) spec.reference_mesh = o->reference_mesh;
    if (given("level")) spec.level = o->level;
    if (given("vertices")) spec.vertices = o->vertices;
    if (given("seed")) spec.seed = o->seed;
    if (given("shape")) spec.shape = o->shape;
    spec.units = o->units.apply(spec.units, !spec.mesh.empty());
    // The ramp: the scene's [stretch], then the flags.
    RampSettings rs;
    rs.force_max_pN = scene.number("stretch.force_max_pN").value_or(200);
    rs.steps = static_cast<int>(scene.integer("stretch.steps").value_or(10));
    rs.snapshots_pN = scene.numbers("stretch.snapshots_pN").value_or(std::vector<double>{});
    std::string solver = scene.string("stretch.solver").value_or("newton");
    const Stopping stopping = o->stopping.resolve(scene, "stretch");
    std::string experiment_file = scene.file("stretch.experiment").value_or("");
    std::vector<std::string> models =
        scene.strings("stretch.bending_models").value_or(std::vector<std::string>{});
    bool plot = scene.boolean("stretch.plot").value_or(true);
    if (given("force")) rs.force_max_pN = o->force_max;
    if (given("steps")) rs.steps = o->steps;
    if (given("snapshots")) rs.snapshots_pN = o->snapshots;
    if (given("solver")) solver = o->solver;
    if (given("experiment")) experiment_file = o->experiment;
    if (given("bending_models")) models = o->bending_models;
    if (o->no_plot) plot = false;
    if (!(rs.force_max_pN > 0 && std::isfinite(rs.force_max_pN)))
      throw Error(scene.where("stretch.force_max_pN", "stretch") +
                  ": stretch.force_max_pN must be positive");
    if (rs.steps < 1)
      throw Error(scene.where("stretch.steps", "stretch") + ": stretch.steps must be at least 1");
    for (const std::string& m : models)
      if (m != "eq4" && m != "eq15")
        throw Error(scene.where("stretch.bending_models", "stretch") +
                    ": stretch.bending_models: unknown model '" + m + "' (eq4 or eq15)");
    core::Parameters params = o->flags.resolve(scene);
    // A generated network is stress-free where it starts (the liquefied network's state)
    // unless the reference is chosen explicitly.
    const bool reference_chosen =
        o->flags.given("--reference") || scene.string("parameters.reference").has_value();
    scene.check_known();  // every key of the scene is one of the above
    if (spec.generated() && !reference_chosen) params.reference = core::Reference::per_link;
    rs.relax.solver = solver_from_string(solver);
    stopping.apply_to(rs.relax);
    rs.progress = !o->quiet;
    // Read first: a bad file fails before any computation.
    const std::vector<TweezersPoint> experiment =
        experiment_file.empty() ? std::vector<TweezersPoint>{} : read_tweezers_csv(experiment_file);
    if (o->dry_run) {
      const nlohmann::json j = {
          {"study", "stretch"},
          {"network", spec.describe()},
          {"parameters", to_json(params)},  // before coarse-graining to the network
          {"force_max_pN", rs.force_max_pN},
          {"steps", rs.steps},
          {"snapshots_pN", rs.snapshots_pN},
          {"solver", solver},
          {"stopping", stopping.to_json()},
          {"bending_models", models},
          {"experiment", experiment_file},
          {"experiment_points", experiment.size()}};
      std::printf("%s\n", spec.with_units(j).dump(2).c_str());
      return 0;
    }
    if (!o->quiet) std::fprintf(stderr, "stretch: %s\n", spec.describe().c_str());
    StartNetwork start = make_network(spec, params.L0_nm);
    if (start.coarse_grain) params = params.coarse_grained(start.mean_link_nm);
    check_input_scale(spec, start, params);
    if (models.empty()) models = {core::to_string(params.bending)};
    {
      const core::Energy e0(start.surface.topology, params, start.reference);
      if (!e0.evaluate(start.surface.x).feasible)
        throw Error(spec.describe() + ": the start is outside the energy's domain: " +
                    core::describe_infeasibility(e0, start.surface.x));
    }
    std::filesystem::create_directories(o->out);
    // From here on, SIGINT and SIGTERM stop the ramp after the step (or Newton iteration) under
    // way, with the outputs and checkpoint of the steps done.
    catch_interrupts();
    bool all_converged = true, interrupted = false;
    std::map<std::string, RampResult> results;
    for (const std::string& model : models) {
      core::Parameters p = params;
      p.bending = model == "eq15" ? core::BendingModel::eq15 : core::BendingModel::eq4;
      const std::string dir = models.size() > 1 ? o->out + "/" + model : o->out;
      std::filesystem::create_directories(dir);
      rs.label = "stretch " + model + ": ";
      // What the ramp is: a resumed ramp must be the same one (docs/cli.md).
      const nlohmann::json fingerprint = {{"network", spec.describe()},
                                          {"reference_mesh", spec.reference_mesh},
                                          {"start", positions_hash(start.surface.x)},
                                          {"vertices", start.surface.topology.num_vertices()},
                                          {"parameters", to_json(p)},
                                          {"force_max_pN", rs.force_max_pN},
                                          {"steps", rs.steps},
                                          {"snapshots_pN", rs.snapshots_pN},
                                          {"solver", solver},
                                          {"stopping", stopping.to_json()},
                                          {"mesh_input", spec.units_json()}};
      RampResult r =
          tweezers_ramp(start.surface, start.reference, p, rs, dir, o->resume, fingerprint);
      all_converged = all_converged && r.converged;
      nlohmann::json out = {
          {"network", spec.describe()},
          {"vertices", start.surface.topology.num_vertices()},
          {"coarse_grained", start.coarse_grain},
          {"parameters", to_json(p)},
          {"loaded_vertices_per_end", core::tweezers_loads(start.surface.x, 1.0).size() / 2},
          {"completed", r.completed()},
          {"interrupted", r.interrupted},
          {"resumed_steps", r.resumed_steps},
          {"steps", r.steps}};
      out.update(spec.units_json());
      if (!scene.empty()) out["scene"] = scene.path();
      if (!experiment.empty())
        out["experiment"] =
            compare_with_experiment(r.curve, experiment, experiment_file, dir, !o->quiet);
      write_atomically(dir + "/tweezers.json",
                       [&](std::ostream& os) { os << out.dump(2) << '\n'; });
      // Cross sections at the snapshot forces (this model's).
      std::ostringstream sec;
      sec << "bending,force_pN,plane,u0_um,v0_um,u1_um,v1_um\n";
      for (const auto& [F, x] : r.snapshots) {
        char prefix[64];
        std::snprintf(prefix, sizeof prefix, "%s,%g", model.c_str(), F);
        write_sections_csv(sec, prefix, {start.surface.topology, x});
      }
      if (!r.snapshots.empty())
        write_atomically(dir + "/sections.csv", [&](std::ostream& os) { os << sec.str(); });
      if (!o->quiet)
        std::fprintf(stderr, "stretch: wrote %s/tweezers.csv and tweezers.json\n", dir.c_str());
      if (r.interrupted) {
        // No figures (the user asked to stop) and no further models.
        const int done = static_cast<int>(r.steps.size());
        if (done == 0)
          std::fprintf(stderr,
                       "stretch: interrupted before the first load step was done; nothing to "
                       "resume\n");
        else
          std::fprintf(stderr,
                       "stretch: interrupted after load step %d of %d (F = %g pN); %s/"
                       "tweezers.checkpoint holds it: the same command with --resume continues "
                       "the ramp\n",
                       done - 1, rs.steps, r.steps.back()["force_pN"].get<double>(), dir.c_str());
        interrupted = true;
        break;
      }
      if (plot) plot_figures("tweezers", dir);
      results.emplace(model, std::move(r));
    }
    if (interrupted) return 130;
    if (models.size() > 1) {
      // Paper Fig. 7: how far apart the shapes of two bending models are at each snapshot.
      const RampResult& a = results.at(models[0]);
      const RampResult& b = results.at(models[1]);
      nlohmann::json cmp = nlohmann::json::array();
      std::ostringstream sec;
      sec << "bending,force_pN,plane,u0_um,v0_um,u1_um,v1_um\n";
      for (const auto& [F, xa] : a.snapshots) {
        const auto it = b.snapshots.find(F);
        if (it == b.snapshots.end()) continue;
        const mesh::Points& xb = it->second;
        // Each shape about its own centre of mass: the loads fix no position.
        const mesh::Points da = xa.colwise() - xa.rowwise().mean();
        const mesh::Points db = xb.colwise() - xb.rowwise().mean();
        const Eigen::VectorXd dist = (da - db).colwise().norm().transpose();
        const auto unit = core::tweezers_loads(start.surface.x, 1.0);
        const Diameters ga = tweezers_diameters(xa, unit), gb = tweezers_diameters(xb, unit);
        cmp.push_back(
            {{"force_pN", F},
             {"max_vertex_distance_nm", dist.maxCoeff()},
             {"mean_vertex_distance_nm", dist.mean()},
             {models[0], {{"axial_um", ga.axial_um}, {"transverse_um", ga.transverse_um}}},
             {models[1], {{"axial_um", gb.axial_um}, {"transverse_um", gb.transverse_um}}},
             {"axial_diff_um", gb.axial_um - ga.axial_um},
             {"transverse_diff_um", gb.transverse_um - ga.transverse_um}});
        for (const auto& [m, x] : {std::pair{models[0], &xa}, std::pair{models[1], &xb}}) {
          char prefix[64];
          std::snprintf(prefix, sizeof prefix, "%s,%g", m.c_str(), F);
          write_sections_csv(sec, prefix, {start.surface.topology, *x});
        }
        if (!o->quiet)
          std::printf(
              "%s vs %s at %g pN: vertices apart by %.1f nm max, %.1f nm mean; axial %.4f vs "
              "%.4f um, transverse %.4f vs %.4f um\n",
              models[0].c_str(), models[1].c_str(), F, dist.maxCoeff(), dist.mean(), ga.axial_um,
              gb.axial_um, ga.transverse_um, gb.transverse_um);
      }
      const nlohmann::json j = {
          {"models", models}, {"network", spec.describe()}, {"comparison", cmp}};
      write_atomically(o->out + "/bending_comparison.json",
                       [&](std::ostream& os) { os << j.dump(2) << '\n'; });
      write_atomically(o->out + "/sections.csv", [&](std::ostream& os) { os << sec.str(); });
      if (plot) plot_figures("sections", o->out);
    }
    return all_converged ? 0 : 4;
  };
}

}  // namespace erythro::studies
