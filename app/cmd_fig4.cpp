// erythro fig4 --out DIR: the paper's Fig. 4 test. A network on the analytic biconcave surface
// (Eq. 14), relaxed free-standing under Eq. 1 with the tweezers parameter set, should stay close
// to that surface; the paper finds Eq. 4 and Eq. 15 bending differ very slightly.
#include <cstdio>

#include "app/cli_params.hpp"
#include "app/commands.hpp"
#include "app/settings_flags.hpp"
#include "studies/fig4.hpp"

namespace erythro::app {

namespace {
// One line per shape: its distance to Eq. 14, diameters and stored shear.
void print_shape(const char* what, const nlohmann::json& c) {
  std::printf(
      "%-10s distance to Eq. 14: max %7.2f nm, mean %6.2f nm; diameter %.3f um, thickness %.3f "
      "um, centre %.3f um",
      what, c.value("distance_max_nm", 0.0), c.value("distance_mean_nm", 0.0),
      c["diameter_um"].get<double>(), c["thickness_um"].get<double>(),
      c["center_thickness_um"].get<double>());
  if (c.contains("triangle_shear_energy_pN_nm"))
    std::printf("; triangle shear %.4g pN nm", c["triangle_shear_energy_pN_nm"].get<double>());
  std::printf("\n");
}
}  // namespace

Action add_fig4_command(CLI::App& app) {
  struct Options {
    std::string out;
    bool quiet = false;
    ParameterFlags flags;
    MeshUnitFlags units;
    StoppingFlags stopping;
    SettingFlags<Fig4Settings> settings{fig4_settings()};
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "fig4",
      "Paper Fig. 4: a network on the analytic biconcave surface, relaxed with Eq. 4 and "
      "with Eq. 15 bending; writes DIR/fig4.json and the relaxed meshes");
  cmd->add_option("--out", o->out, "output directory")->required();
  o->settings.add_to(*cmd);
  o->units.add_to(*cmd);
  o->stopping.add_to(*cmd);
  cmd->add_flag("--quiet", o->quiet, "no progress lines on stderr");
  o->flags.add_to(*cmd);
  return [o] {
    Fig4Study study;
    o->settings.apply(study.settings);
    study.units = o->units.apply({}, !study.settings.mesh.empty());
    study.parameters = o->flags.resolve();
    study.reference_chosen = o->flags.given("--reference");
    study.stopping = o->stopping.resolve(Scene(), "");
    const nlohmann::json j = run_fig4(study, o->out, o->quiet);
    for (const char* shape : {"analytic", "start", "eq4", "eq15"}) print_shape(shape, j[shape]);
    const auto& d = j["eq4_vs_eq15"];
    std::printf("eq4 vs eq15: max vertex distance %.3f nm, mean %.3f nm\nwrote %s/fig4.json\n",
                d["max_vertex_distance_nm"].get<double>(),
                d["mean_vertex_distance_nm"].get<double>(), o->out.c_str());
    return 0;
  };
}

}  // namespace erythro::app
