// erythro stretch [MESH] --out DIR [--scene FILE]: the optical-tweezers force ramp of the paper
// (Figs. 6-8), studies::run_stretch. Flags override the scene's [network], [parameters] and
// [stretch] keys.
#include <cstdio>

#include "app/cli_params.hpp"
#include "app/commands.hpp"
#include "app/figures.hpp"
#include "app/settings_flags.hpp"
#include "studies/interrupt.hpp"
#include "studies/stretch.hpp"

namespace erythro::app {

namespace {
// What the user needs to continue an interrupted ramp.
void report_interruption(const StretchResult& r, const StretchStudy& study) {
  const std::string& model = r.models[r.ramps.size() - 1];
  const RampResult& ramp = r.ramps.at(model);
  const int done = static_cast<int>(ramp.steps.size());
  if (done == 0)
    std::fprintf(stderr,
                 "stretch: interrupted before the first load step was done; nothing to resume\n");
  else
    std::fprintf(stderr,
                 "stretch: interrupted after load step %d of %d (F = %g pN); %s/"
                 "tweezers.checkpoint holds it: the same command with --resume continues the "
                 "ramp\n",
                 done - 1, study.settings.steps, ramp.steps.back()["force_pN"].get<double>(),
                 r.dirs.at(model).c_str());
}
}  // namespace

Action add_stretch_command(CLI::App& app) {
  struct Options {
    StudyFlags study;
    bool resume = false;
    NetworkFlags network;
    ParameterFlags flags;
    StoppingFlags stopping;
    SettingFlags<StretchSettings> settings{stretch_settings()};
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "stretch",
      "Optical-tweezers force ramp (paper Figs. 6-8): quasi-static equilibrium at each load "
      "step; writes DIR/tweezers.csv, tweezers.json and tweezers.png");
  o->network.add_to(*cmd);
  o->study.add_to(*cmd, "stretch", "studies/scenes/fig8.toml");
  o->settings.add_to(*cmd);
  o->stopping.add_to(*cmd);
  cmd->add_flag("--resume", o->resume,
                "continue an interrupted ramp from DIR/tweezers.checkpoint if it exists (same "
                "settings)");
  o->flags.add_to(*cmd);
  return [o] {
    const Scene scene = o->study.scene();
    StretchStudy study;
    study.network = o->network.resolve(scene);
    read_settings(stretch_settings(), scene, "stretch", study.settings);
    o->settings.apply(study.settings);
    study.stopping = o->stopping.resolve(scene, "stretch");
    study.parameters = o->flags.resolve(scene);
    study.reference_chosen =
        o->flags.given("--reference") || scene.string("parameters.reference").has_value();
    study.scene = scene.path();
    scene.check_known();  // every key of the scene is one of the above
    if (o->study.dry_run) {
      std::printf("%s\n", study.to_json().dump(2).c_str());
      return 0;
    }
    // SIGINT and SIGTERM stop the ramp after the step (or Newton iteration) under way, with the
    // outputs and checkpoint of the steps done.
    catch_interrupts();
    const StretchResult r = run_stretch(study, o->study.out, o->resume, o->study.quiet);
    if (r.interrupted) {
      report_interruption(r, study);
      return 130;
    }
    if (study.settings.plot) {
      for (const auto& [model, dir] : r.dirs) {
        plot_figures("tweezers", dir);
        if (!study.settings.sensitivities.empty()) plot_figures("sensitivities", dir);
      }
      if (r.models.size() > 1) plot_figures("sections", o->study.out);
    }
    return r.converged ? 0 : 4;
  };
}

}  // namespace erythro::app
