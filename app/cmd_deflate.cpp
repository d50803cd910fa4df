// erythro deflate --scene studies/scenes/fig5.toml --out DIR: the paper's volume-deflation
// study (Fig. 5, Eqs. 16-17) over a sweep of bending constants; writes DIR/deflation.json.
#include <cmath>
#include <filesystem>

#include "app/cli_params.hpp"
#include "app/commands.hpp"
#include "app/figures.hpp"
#include "app/settings_flags.hpp"
#include "base/error.hpp"
#include "studies/deflation.hpp"
#include "studies/interrupt.hpp"
#include "studies/network.hpp"
#include "studies/scene.hpp"

namespace erythro::app {

namespace {
// One line per case: its shape, energy, reduced volume, diameter and centre thickness.
bool print_cases(const nlohmann::json& out) {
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
    std::printf("%-22s %-12s %-16.8g %-9.4f %-9.3f %-9.3f\n", c["name"].get<std::string>().c_str(),
                c["shape"].get<std::string>().c_str(), c["energy_pN_nm"]["total"].get<double>(),
                c["reduced_volume"].get<double>(), c["max_diameter_um"].get<double>(),
                c["center_thickness_um"].get<double>());
  }
  return all_found;
}
}  // namespace

Action add_deflate_command(CLI::App& app) {
  struct Options {
    StudyFlags study;
    NetworkFlags network;
    ParameterFlags flags{"deflation"};
    StoppingFlags stopping;
    SettingFlags<DeflateSettings> settings{deflate_settings()};
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "deflate",
      "Volume deflation (paper Fig. 5, Eqs. 16-17): a spherical network deflated at fixed area "
      "to 65% of its volume, per bending constant; writes DIR/deflation.json");
  o->study.add_to(*cmd, "deflate", "studies/scenes/fig5.toml");
  o->network.add_to(*cmd, NetworkFlags::Input::option);
  o->settings.add_to(*cmd);
  o->stopping.add_to(*cmd);
  o->flags.add_to(*cmd);
  return [o] {
    const Scene scene = o->study.scene();
    DeflateStudy study;
    NetworkSpec defaults;
    defaults.shape = "sphere";
    study.network = o->network.resolve(scene, defaults);
    if (study.network.shape != "sphere")
      throw Error(scene.where("network.shape", "deflate") +
                  ": network.shape: deflation starts from the sphere");
    read_settings(deflate_settings(), scene, "deflate", study.settings);
    o->settings.apply(study.settings);
    study.stopping = o->stopping.resolve(scene, "deflate");
    study.parameters = o->flags.resolve(scene);
    study.scene = scene.path();
    scene.check_known();
    if (o->study.dry_run) {
      std::printf("%s\n", study.to_json().dump(2).c_str());
      return 0;
    }
    // SIGINT and SIGTERM stop the sweep in the Newton iteration under way; deflation.json keeps
    // the cases done.
    catch_interrupts();
    nlohmann::json out;
    try {
      out = run_deflate(study, o->study.out, o->study.quiet);
    } catch (const RelaxStopped&) {
      std::fprintf(stderr, "deflate: interrupted; %s/deflation.json holds the cases done\n",
                   o->study.out.c_str());
      return 130;
    }
    const bool all_found = print_cases(out);
    std::printf("wrote %s/deflation.json\n", o->study.out.c_str());
    if (study.settings.plot) plot_figures("deflation", o->study.out);
    return all_found ? 0 : 4;
  };
}

}  // namespace erythro::app
