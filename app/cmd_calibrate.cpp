// erythro calibrate --scene FILE --out DIR: fits model parameters to optical-tweezers data by
// Levenberg-Marquardt on the implicit-function Jacobian, and predicts a held-out data set
// (studies::run_calibration). Flags override the scene's [network], [parameters] and
// [calibrate] keys.
#include <cstdio>

#include "app/cli_params.hpp"
#include "app/commands.hpp"
#include "app/figures.hpp"
#include "app/settings_flags.hpp"
#include "studies/calibration.hpp"

namespace erythro::app {

Action add_calibrate_command(CLI::App& app) {
  struct Options {
    StudyFlags study;
    NetworkFlags network;
    ParameterFlags flags;
    StoppingFlags stopping;
    SettingFlags<CalibrationSettings> settings{calibration_settings()};
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "Fit model parameters to optical-tweezers data (Levenberg-Marquardt on the IFT "
      "Jacobian) with a held-out prediction; writes DIR/calibration.json and calibration.png");
  o->network.add_to(*cmd);
  o->study.add_to(*cmd, "calibrate", "studies/scenes/calibrate_mills.toml");
  o->settings.add_to(*cmd);
  o->stopping.add_to(*cmd);
  o->flags.add_to(*cmd);
  return [o] {
    const Scene scene = o->study.scene();
    CalibrationStudy study;
    study.network = o->network.resolve(scene);
    read_settings(calibration_settings(), scene, "calibrate", study.settings);
    o->settings.apply(study.settings);
    study.stopping = o->stopping.resolve(scene, "calibrate");
    study.parameters = o->flags.resolve(scene);
    study.reference_chosen =
        o->flags.given("--reference") || scene.string("parameters.reference").has_value();
    study.scene = scene.path();
    scene.check_known();
    if (o->study.dry_run) {
      std::printf("%s\n", study.to_json().dump(2).c_str());
      return 0;
    }
    const CalibrationResult r = run_calibration(study, o->study.out, o->study.quiet);
    if (study.settings.plot) plot_figures("calibration", o->study.out);
    return r.converged ? 0 : 4;
  };
}

}  // namespace erythro::app
