// erythro deflate --scene studies/scenes/fig5.toml --out DIR: the paper's volume-deflation
// study (Fig. 5, Eqs. 16-17) over a sweep of bending constants; writes DIR/deflation.json.
#include <cmath>
#include <filesystem>

#include "mesh/error.hpp"
#include "studies/cli_params.hpp"
#include "studies/commands.hpp"
#include "studies/deflation.hpp"
#include "studies/figures.hpp"
#include "studies/network.hpp"
#include "studies/scene.hpp"

namespace erythro::studies {

Action add_deflate_command(CLI::App& app) {
  struct Options {
    std::string out, scene, mesh, solver;
    std::vector<double> k_bend_values;
    int level = 6, vertices = 28673, steps = 10;
    uint64_t seed = 1;
    bool quiet = false, no_plot = false, no_stability = false, dry_run = false;
    std::map<std::string, CLI::Option*> opt;
    ParameterFlags flags{"deflation"};
    MeshUnitFlags units;
    StoppingFlags stopping;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "deflate",
      "Volume deflation (paper Fig. 5, Eqs. 16-17): a spherical network deflated at fixed area "
      "to 65% of its volume, per bending constant; writes DIR/deflation.json");
  auto& opt = o->opt;
  cmd->add_option("--out", o->out, "output directory")->required();
  cmd->add_option("--scene", o->scene, "scene file (TOML, e.g. studies/scenes/fig5.toml)");
  opt["mesh"] = cmd->add_option("--mesh", o->mesh,
                                "spherical network file (.off, .ply, .obj, .stl, .vtk or .vtp) "
                                "[generated: the paper's]");
  o->units.add_to(*cmd);
  opt["level"] = cmd->add_option("--level", o->level, "generated network: icosahedron level [6]")
                     ->check(CLI::Range(1, 8));
  opt["vertices"] =
      cmd->add_option("--vertices", o->vertices, "generated network: vertices kept [28673]")
          ->check(CLI::PositiveNumber);
  opt["seed"] = cmd->add_option("--seed", o->seed, "decimation and perturbation seed [1]");
  opt["k_bend"] = cmd->add_option("--k-bend-values", o->k_bend_values,
                                  "bending constants to sweep (kBT), comma-separated "
                                  "[69,200,1000,4000]")
                      ->delimiter(',')
                      ->check(CLI::PositiveNumber);
  opt["steps"] = cmd->add_option("--steps", o->steps, "deflation steps (Eq. 16) [10]")
                     ->check(CLI::Range(1, 10000));
  opt["solver"] = cmd->add_option("--solver", o->solver, "newton, lbfgs, fire or cgmd [newton]")
                      ->check(CLI::IsMember(solver_names()));
  o->stopping.add_to(*cmd);
  cmd->add_flag("--no-stability", o->no_stability, "skip the Hessian eigenvalues (and Eq. 17)");
  cmd->add_flag("--no-plot", o->no_plot, "no PNG figure");
  cmd->add_flag("--dry-run", o->dry_run,
                "check the scene and flags, print the resolved settings as JSON, run nothing");
  cmd->add_flag("--quiet", o->quiet, "no progress lines on stderr");
  o->flags.add_to(*cmd);
  return [o] {
    auto given = [&](const char* name) { return o->opt.at(name)->count() > 0; };
    const Scene scene = o->scene.empty() ? Scene() : Scene::read(o->scene);
    scene.expect_study("deflate");
    NetworkSpec defaults;
    defaults.shape = "sphere";
    NetworkSpec spec = NetworkSpec::from_scene(scene, defaults);
    if (given("mesh")) spec.mesh = o->mesh;
    if (given("level")) spec.level = o->level;
    if (given("vertices")) spec.vertices = o->vertices;
    if (given("seed")) spec.seed = o->seed;
    spec.units = o->units.apply(spec.units, !spec.mesh.empty());
    if (spec.shape != "sphere")
      throw Error(scene.where("network.shape", "deflate") +
                  ": network.shape: deflation starts from the sphere");
    DeflationSettings ds;
    std::vector<double> k_values =
        scene.numbers("deflate.k_bend_kBT").value_or(std::vector<double>{69, 200, 1000, 4000});
    const std::vector<double> scaled_k =
        scene.numbers("deflate.inplane_scaled_k_bend_kBT").value_or(std::vector<double>{69});
    const double inplane_scale = scene.number("deflate.inplane_scale").value_or(0.01);
    const double area_um2 = scene.number("deflate.area_um2").value_or(134.1);
    ds.final_volume_fraction = scene.number("deflate.final_volume_fraction").value_or(0.65);
    ds.steps = static_cast<int>(scene.integer("deflate.steps").value_or(10));
    ds.start_perturbation_nm = scene.number("deflate.start_perturbation_nm").value_or(1.0);
    ds.mode_perturbation_nm = scene.number("deflate.mode_perturbation_nm").value_or(50.0);
    ds.eigenvalues = static_cast<int>(scene.integer("deflate.eigenvalues").value_or(4));
    ds.stability = scene.boolean("deflate.stability").value_or(true);
    ds.critical_bisections =
        static_cast<int>(scene.integer("deflate.critical_bisections").value_or(4));
    std::string solver = scene.string("deflate.solver").value_or("newton");
    const Stopping stopping = o->stopping.resolve(scene, "deflate");
    ds.final_residual_pN = scene.number("deflate.final_residual_pN").value_or(1e-7);
    if (!(ds.final_residual_pN > 0))
      throw Error(scene.where("deflate.final_residual_pN", "deflate") +
                  ": deflate.final_residual_pN must be positive");
    bool plot = scene.boolean("deflate.plot").value_or(true);
    ds.seed = spec.seed;
    if (given("k_bend")) k_values = o->k_bend_values;
    if (given("steps")) ds.steps = o->steps;
    if (given("solver")) solver = o->solver;
    if (o->no_stability) ds.stability = false;
    if (o->no_plot) plot = false;
    core::Parameters params = o->flags.resolve(scene);
    scene.check_known();
    if (!(ds.final_volume_fraction > 0 && ds.final_volume_fraction <= 1))
      throw Error(scene.where("deflate.final_volume_fraction", "deflate") +
                  ": deflate.final_volume_fraction must be in (0, 1]");
    if (ds.steps < 1)
      throw Error(scene.where("deflate.steps", "deflate") + ": deflate.steps must be at least 1");
    if (ds.eigenvalues < 1)
      throw Error(scene.where("deflate.eigenvalues", "deflate") +
                  ": deflate.eigenvalues must be at least 1");
    if (!(area_um2 > 0))
      throw Error(scene.where("deflate.area_um2", "deflate") +
                  ": deflate.area_um2 must be positive");
    if (!(inplane_scale >= 0))
      throw Error(scene.where("deflate.inplane_scale", "deflate") +
                  ": deflate.inplane_scale must be >= 0");
    for (double k : k_values)
      if (!(k > 0))
        throw Error(scene.where("deflate.k_bend_kBT", "deflate") +
                    ": deflate.k_bend_kBT values must be positive");
    ds.relax.solver = solver_from_string(solver);
    stopping.apply_to(ds.relax);
    ds.progress = !o->quiet;
    std::vector<DeflationCase> cases;
    for (double k : k_values) cases.push_back({k, 1.0});
    for (double k : scaled_k) cases.push_back({k, inplane_scale});
    if (o->dry_run) {
      nlohmann::json jc = nlohmann::json::array();
      for (const DeflationCase& c : cases)
        jc.push_back({{"k_bend_kBT", c.k_bend_kBT}, {"inplane_scale", c.inplane_scale}});
      const nlohmann::json j = {{"study", "deflate"},
                                {"network", spec.describe()},
                                {"parameters", to_json(params)},
                                {"cases", jc},
                                {"area_um2", area_um2},
                                {"final_volume_fraction", ds.final_volume_fraction},
                                {"steps", ds.steps},
                                {"stability", ds.stability},
                                {"solver", solver},
                                {"stopping", stopping.to_json()},
                                {"final_residual_pN", ds.final_residual_pN}};
      std::printf("%s\n", spec.with_units(j).dump(2).c_str());
      return 0;
    }

    if (!o->quiet) std::fprintf(stderr, "deflate: %s\n", spec.describe().c_str());
    StartNetwork start = make_network(spec, params.L0_nm);
    {
      // The file as read (before the scaling below), with the reference deflation uses.
      core::Parameters p = params;
      p.reference = core::Reference::per_link;
      check_input_scale(spec, start, p);
    }
    // The paper's sphere: area 134.1 um^2 (pi D0^2); the network is scaled to it exactly.
    mesh::Surface sphere = std::move(start.surface);
    const double scale = std::sqrt(area_um2 * 1e6 / mesh::total_area(sphere.topology, sphere.x));
    sphere.x *= scale;
    if (start.coarse_grain) params = params.coarse_grained(mean_link_length(sphere));
    std::filesystem::create_directories(o->out);
    nlohmann::json header = {{"network", spec.describe()},
                             {"vertices", sphere.topology.num_vertices()},
                             {"coarse_grained", start.coarse_grain},
                             {"parameters", to_json(params)},
                             {"steps", ds.steps},
                             {"stopping", stopping.to_json()},
                             {"final_volume_fraction", ds.final_volume_fraction}};
    header.update(spec.units_json());
    if (!scene.empty()) header["scene"] = scene.path();
    const nlohmann::json out = run_deflation(sphere, params, cases, ds, o->out, header);
    // A summary table.
    std::printf("%-22s %-12s %-16s %-9s %-9s %-9s\n", "case", "shape", "energy (pN nm)", "v",
                "D (um)", "centre");
    bool all_found = true;
    for (const auto& c : out["cases"]) {
      if (!c.contains("energy_pN_nm")) {
        all_found = false;
        std::printf("%-22s %-12s (no converged stable end state)\n",
                    c["name"].get<std::string>().c_str(), "-");
        continue;
      }
      std::printf("%-22s %-12s %-16.8g %-9.4f %-9.3f %-9.3f\n",
                  c["name"].get<std::string>().c_str(), c["shape"].get<std::string>().c_str(),
                  c["energy_pN_nm"]["total"].get<double>(), c["reduced_volume"].get<double>(),
                  c["max_diameter_um"].get<double>(), c["center_thickness_um"].get<double>());
    }
    std::printf("wrote %s/deflation.json\n", o->out.c_str());
    if (plot) plot_figures("deflation", o->out);
    return all_found ? 0 : 4;
  };
}

}  // namespace erythro::studies
