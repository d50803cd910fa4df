// erythro: spectrin-level red blood cell mechanics (Li, Dao, Lim & Suresh, Biophys. J. 2005).
#include <iostream>
#include <map>

#include "app/commands.hpp"
#include "base/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"erythro: spectrin-level mechanics of the red blood cell membrane"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "erythro 0.1.0");
  std::map<CLI::App*, erythro::app::Action> actions;
  auto add = [&](erythro::app::Action a) { actions[app.get_subcommands({}).back()] = a; };
  add(erythro::app::add_demo_command(app));
  add(erythro::app::add_energy_command(app));
  add(erythro::app::add_moduli_command(app));
  add(erythro::app::add_mesh_command(app));
  add(erythro::app::add_sphere_bending_command(app));
  add(erythro::app::add_relax_command(app));
  add(erythro::app::add_fig4_command(app));
  add(erythro::app::add_stretch_command(app));
  add(erythro::app::add_calibrate_command(app));
  add(erythro::app::add_deflate_command(app));
  add(erythro::app::add_generate_command(app));
  add(erythro::app::add_md_command(app));
  add(erythro::app::add_md_check_command(app));
  add(erythro::app::add_sweep_command(app));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    for (auto& [sub, action] : actions)
      if (sub->parsed()) return action();
  } catch (const erythro::Error& e) {
    std::cerr << "erythro: error: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "erythro: internal error: " << e.what() << '\n';
    return 3;
  }
  return 1;
}
