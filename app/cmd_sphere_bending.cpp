// erythro sphere-bending: convergence of the Eq. 4 bending energy of icospheres.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/cli_params.hpp"
#include "app/commands.hpp"
#include "base/error.hpp"
#include "core/units.hpp"
#include "studies/sphere_bending.hpp"

namespace erythro::app {

Action add_sphere_bending_command(CLI::App& app) {
  struct Options {
    int min_level = 1, max_level = 7;
    double radius = 3270;
    double k_bend = 200;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "sphere-bending",
      "Bending energy (Eq. 4, theta0 = 0) of icospheres against 8 pi kappa and the small-angle "
      "prediction for each tessellation (a convergence table)");
  cmd->add_option("--min-level", o->min_level, "coarsest icosphere level [1]")
      ->check(CLI::Range(0, 9));
  cmd->add_option("--max-level", o->max_level, "finest icosphere level [7]")
      ->check(CLI::Range(0, 9));
  cmd->add_option("--radius", o->radius, "sphere radius in nm [3270]")->check(positive("nm"));
  cmd->add_flag("--json", o->json, "print JSON instead of a markdown table");
  cmd->add_option("--k-bend", o->k_bend, "bending constant k_bend of Eq. 4 (kBT) [200]")
      ->check(positive("kBT"));
  return [o] {
    if (o->min_level > o->max_level)
      throw Error("--min-level " + std::to_string(o->min_level) + " exceeds --max-level " +
                  std::to_string(o->max_level));
    core::Parameters p;
    p.k_bend_kBT = o->k_bend;
    const auto rows = sphere_bending_table(p, o->min_level, o->max_level, o->radius);
    const double k = p.k_bend_kBT * core::units::kBT;
    const double eight_pi_kappa = 4 * core::units::pi * k / std::sqrt(3.0);
    if (o->json) {
      nlohmann::json j = nlohmann::json::array();
      for (const auto& r : rows)
        j.push_back({{"level", r.level},
                     {"vertices", r.vertices},
                     {"energy_pN_nm", r.energy_pN_nm},
                     {"predicted_pN_nm", r.predicted_pN_nm},
                     {"shape_factor", r.shape_factor},
                     {"eight_pi_kappa_pN_nm", eight_pi_kappa}});
      std::cout << j.dump(2) << '\n';
      return 0;
    }
    std::printf("8 pi kappa = 4 pi k_bend / sqrt(3) = %.6g pN nm (k_bend = %g kBT)\n\n",
                eight_pi_kappa, p.k_bend_kBT);
    std::printf(
        "| level | vertices | F_bend (pN nm) | F / 8 pi kappa | shape factor S | F / (S 8 pi "
        "kappa) - 1 |\n");
    std::printf("|---|---|---|---|---|---|\n");
    for (const auto& r : rows)
      std::printf("| %d | %d | %.6g | %.6f | %.6f | %.3e |\n", r.level, r.vertices, r.energy_pN_nm,
                  r.energy_pN_nm / eight_pi_kappa, r.shape_factor,
                  r.energy_pN_nm / r.predicted_pN_nm - 1.0);
    return 0;
  };
}

}  // namespace erythro::app
