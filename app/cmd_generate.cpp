// erythro generate --scene studies/scenes/fig2a.toml --out DIR: a liquefied random network
// (paper Figs. 2-3), or a network re-liquefied on a triangulated shape; writes the network,
// DIR/stats.json and a render.
#include <cstdio>

#include "app/cli_params.hpp"
#include "app/commands.hpp"
#include "app/figures.hpp"
#include "app/settings_flags.hpp"
#include "base/error.hpp"
#include "studies/generate.hpp"
#include "studies/scene.hpp"

namespace erythro::app {

namespace {
// The network's size, its degrees by the R_C rule, the shear it stores, and the paper's
// histogram's largest difference.
void print_summary(const std::string& name, const nlohmann::json& stats, const std::string& out) {
  std::printf("%s: %d vertices, area %.2f um^2, volume %.2f um^3, %.0f s\n", name.c_str(),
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
  std::printf("wrote %s/stats.json, network.ply, network.vtp, links.vtp\n", out.c_str());
}
}  // namespace

Action add_generate_command(CLI::App& app) {
  struct Options {
    std::string out, scene, mesh;
    bool quiet = false, dry_run = false;
    MeshUnitFlags units;
    SettingFlags<GenerateSettings> settings{generate_settings()};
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
  o->settings.add_to(*cmd);  // --seed, --no-plot
  cmd->add_flag("--dry-run", o->dry_run,
                "check the scene, print the resolved settings as JSON, run nothing");
  cmd->add_flag("--quiet", o->quiet, "no progress lines on stderr");
  return [o] {
    const Scene scene = Scene::read(o->scene);
    GenerateStudy study = GenerateStudy::from_scene(scene, o->mesh);
    o->settings.apply(study.settings);
    study.units = o->units.apply(study.units, study.settings.reads_mesh());
    scene.check_known();
    if (o->dry_run) {
      std::printf("%s\n", study.to_json().dump(2).c_str());
      return 0;
    }
    const GenerateResult r = run_generate(study, o->out, !o->quiet);
    print_summary(r.stats["network"].get<std::string>(), r.stats, o->out);
    if (study.settings.plot) plot_figures("network", o->out);
    return 0;
  };
}

}  // namespace erythro::app
