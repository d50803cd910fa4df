// erythro moduli [params]: homogenized moduli, measured from the energy and in closed form.
#include <cstdio>
#include <iostream>

#include "app/cli_params.hpp"
#include "app/commands.hpp"
#include "core/moduli.hpp"
#include "studies/report.hpp"

namespace erythro::app {

Action add_moduli_command(CLI::App& app) {
  struct Options {
    bool json = false;
    ParameterFlags flags;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "moduli",
      "Homogenized moduli (mu, K, E, nu, kappa) measured from the energy of a flat "
      "periodic patch, beside their closed forms");
  cmd->add_flag("--json", o->json, "print one JSON object instead of a table");
  o->flags.add_to(*cmd, ParameterFlags::Scope::lattice);
  return [o] {
    const core::Moduli m = core::homogenized_moduli(o->flags.resolve());
    if (o->json)
      std::cout << moduli_json(m).dump(2) << '\n';
    else
      print_moduli_table(std::cout, m);
    return 0;
  };
}

}  // namespace erythro::app
