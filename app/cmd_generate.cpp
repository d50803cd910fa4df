// erythro generate --scene studies/scenes/fig2a.toml --out DIR: a liquefied random network
// (paper Figs. 2-3), or a network re-liquefied on a triangulated shape; writes the network,
// DIR/stats.json and a render.
#include <cstdio>

#include "app/cli_params.hpp"
#include "app/commands.hpp"
#include "app/figures.hpp"
#include "base/error.hpp"
#include "studies/generate.hpp"
#include "studies/scene.hpp"

namespace erythro::app {

Action add_generate_command(CLI::App& app) {
  struct Options {
    std::string out, scene, mesh;
    uint64_t seed = 1;
    bool quiet = false, no_plot = false, dry_run = false;
    CLI::Option* seed_opt = nullptr;
    MeshUnitFlags units;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "generate",
      "Liquefied random network (paper Figs. 2-3): a Lennard-Jones or Stillinger-Weber liquid "
      "on a surface, melted and quenched; writes DIR/network.ply, DIR/stats.json and a render");
  cmd->add_option("--scene", o->scene, "scene file (TOML, e.g. studies/scenes/fig2a.toml)")
      ->required();
  cmd->add_option("--out", o->out, "output directory")->required();
  cmd->add_option("--mesh", o->mesh,
                  "re-liquefy this network (.off, .ply, .obj, .stl, .vtk, .vtp) on its own "
                  "shape: the start and the surface")
      ->check(CLI::ExistingFile);
  o->units.add_to(*cmd);
  o->seed_opt =
      cmd->add_option("--seed", o->seed, "seed of the deletions and the thermostat [scene]");
  cmd->add_flag("--no-plot", o->no_plot, "no PNG render");
  cmd->add_flag("--dry-run", o->dry_run,
                "check the scene, print the resolved settings as JSON, run nothing");
  cmd->add_flag("--quiet", o->quiet, "no progress lines on stderr");
  return [o] {
    const Scene scene = Scene::read(o->scene);
    GenerateSettings s = GenerateSettings::from_scene(scene, o->mesh);
    s.mesh_units = o->units.apply(s.mesh_units, s.reads_mesh());
    const bool plot = scene.boolean("statistics.plot").value_or(true) && !o->no_plot;
    scene.check_known();
    if (o->seed_opt->count() > 0) s.seed = o->seed;
    if (o->dry_run) {
      std::printf("%s\n", s.to_json().dump(2).c_str());
      return 0;
    }
    const nlohmann::json stats = run_generate(s, o->out, !o->quiet);
    std::printf("%s: %d vertices, area %.2f um^2, volume %.2f um^3, %.0f s\n", s.name.c_str(),
                stats["vertices"].get<int>(), stats["area_um2"].get<double>(),
                stats["volume_um3"].get<double>(), stats["wall_s"].get<double>());
    std::printf("degree (links closer than R_C = %.4g nm):", stats["r_c_nm"].get<double>());
    for (const auto& [d, pct] : stats["degree_histogram"].items())
      std::printf("  %s: %.1f%%", d.c_str(), pct.get<double>());
    std::printf("\n");
    std::printf("triangle shear energy: start %.4g pN nm, network %.4g pN nm\n",
                stats["triangle_shear"]["start_pN_nm"].get<double>(),
                stats["triangle_shear"]["network_pN_nm"].get<double>());
    if (stats.contains("max_difference_pp"))
      std::printf("largest difference from the paper: %.1f percentage points\n",
                  stats["max_difference_pp"].get<double>());
    std::printf("wrote %s/stats.json, network.ply, network.vtp, links.vtp\n", o->out.c_str());
    if (plot) plot_figures("network", o->out);
    return 0;
  };
}

}  // namespace erythro::app
