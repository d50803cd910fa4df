// erythro md [MESH] --out DIR [--scene FILE]: thermal CGMD of a network, the paper's path
// (Eq. 13), studies::run_md_study; erythro md-check: CGMD against Newton on the tweezers
// stretch, studies::run_md_check. Flags override the scene's [network], [parameters] and [md]
// (or [md_check]) keys.
#include <cstdio>

#include "app/cli_params.hpp"
#include "app/commands.hpp"
#include "app/figures.hpp"
#include "app/settings_flags.hpp"
#include "studies/md_check.hpp"
#include "studies/md_study.hpp"

namespace erythro::app {

namespace {

// The flags of a CGMD study (md or md-check) over its scene table.
template <class S>
struct CgmdOptions {
  explicit CgmdOptions(const std::vector<Setting<S>>& table) : settings(table) {}
  StudyFlags study;
  NetworkFlags network;
  ParameterFlags flags;
  SettingFlags<S> settings;
  bool resume = false;
};

// The study of the scene and the flags (`table`: "md" or "md_check"); false if only a dry run
// was asked for (its JSON printed).
template <class Study, class S>
bool resolve(const CgmdOptions<S>& o, const std::vector<Setting<S>>& table, const char* key,
             Study& study) {
  const Scene scene = o.study.scene();
  study.network = o.network.resolve(scene, study.network);
  read_settings(table, scene, key, study.settings);
  o.settings.apply(study.settings);
  study.parameters = o.flags.resolve(scene);
  study.reference_chosen =
      o.flags.given("--reference") || scene.string("parameters.reference").has_value();
  study.scene = scene.path();
  scene.check_known();  // every key of the scene is one of the above
  if (o.study.dry_run) std::printf("%s\n", study.to_json().dump(2).c_str());
  return !o.study.dry_run;
}

// The run's averages, on stderr.
void print_summary(const MdStudyResult& r, const std::string& dir) {
  const nlohmann::json& s = r.md.summary;
  const nlohmann::json& avg = s["averages"];
  auto mean_error = [&](const char* key) {
    return std::pair{avg[key]["mean"].get<double>(), avg[key]["error"].get<double>()};
  };
  const auto [T, dT] = mean_error("temperature_K");
  std::fprintf(stderr, "md: %lld steps of %.4g ns, %.1f s (%.0f steps/s); <T> = %.2f +- %.2f K",
               static_cast<long long>(s["steps"].get<int64_t>()), s["dt_ns"].get<double>(),
               s["wall_s"].get<double>(), s["steps_per_s"].get<double>(), T, dT);
  if (r.loaded) {
    const auto [a, da] = mean_error("axial_um");
    const auto [t, dt] = mean_error("transverse_um");
    std::fprintf(stderr, ", <axial> = %.4f +- %.4f um, <transverse> = %.4f +- %.4f um", a, da, t,
                 dt);
  }
  std::fprintf(stderr, "\nmd: wrote %s/md.csv, md.json, final.ply, md.checkpoint\n", dir.c_str());
}

}  // namespace

Action add_md_command(CLI::App& app) {
  auto o = std::make_shared<CgmdOptions<MdSettings>>(md_settings());
  CLI::App* cmd = app.add_subcommand(
      "md",
      "Thermal CGMD (paper Eq. 13): Gear predictor-corrector with a Berendsen thermostat, "
      "optionally under the tweezers load; writes DIR/md.csv, md.json, final.ply");
  o->network.add_to(*cmd);
  o->study.add_to(*cmd, "md", "studies/scenes/md.toml");
  o->settings.add_to(*cmd);
  cmd->add_flag("--resume", o->resume,
                "continue from DIR/md.checkpoint if it exists (same settings; --steps may grow)");
  o->flags.add_to(*cmd);
  return [o] {
    MdStudy study;
    if (!resolve(*o, md_settings(), "md", study)) return 0;
    const MdStudyResult r = run_md_study(study, o->study.out, o->resume, o->study.quiet);
    if (study.settings.plot) plot_figures("md", o->study.out);
    if (!o->study.quiet) print_summary(r, o->study.out);
    if (r.md.interrupted) {
      std::fprintf(stderr, "md: interrupted at step %lld; --resume continues it\n",
                   static_cast<long long>(r.md.summary["steps"].get<int64_t>()));
      return 130;
    }
    if (!r.md.failure.empty()) {
      std::fprintf(stderr, "erythro: md stopped: %s\n", r.md.failure.c_str());
      return 4;
    }
    return 0;
  };
}

// erythro md-check --out DIR [--scene FILE]: its default network is the coarse-grained
// 1,793-vertex one (studies::md_check_network), where the thermal runs take minutes.
Action add_md_check_command(CLI::App& app) {
  auto o = std::make_shared<CgmdOptions<MdCheckSettings>>(md_check_settings());
  CLI::App* cmd = app.add_subcommand(
      "md-check",
      "Cross-validation of CGMD against Newton on the tweezers stretch: damped CGMD and FIRE "
      "against the Newton minimum, thermal averages at 300 K against the quasi-static "
      "diameters; writes DIR/md_check.csv, md_check.json, md_check.png");
  o->network.add_to(*cmd);
  o->study.add_to(*cmd, "md-check", "studies/scenes/md_check.toml");
  o->settings.add_to(*cmd);
  o->flags.add_to(*cmd);
  return [o] {
    MdCheckStudy study;
    if (!resolve(*o, md_check_settings(), "md_check", study)) return 0;
    run_md_check(study, o->study.out, o->study.quiet);
    if (study.settings.plot) plot_figures("md-check", o->study.out);
    return 0;
  };
}

}  // namespace erythro::app
