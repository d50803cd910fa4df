#pragma once
// The subcommands of the `erythro` program, one file each (docs/cli.md).
#include <CLI/CLI.hpp>
#include <functional>

namespace erythro::studies {}

namespace erythro::app {

// The program is a layer over the study library: its files name the library's calls unqualified.
using namespace erythro::studies;

// Each registers its subcommand and returns the action to run if it was chosen.
using Action = std::function<int()>;
Action add_energy_command(CLI::App& app);
Action add_moduli_command(CLI::App& app);
Action add_mesh_command(CLI::App& app);
Action add_demo_command(CLI::App& app);
Action add_sphere_bending_command(CLI::App& app);
Action add_relax_command(CLI::App& app);
Action add_fig4_command(CLI::App& app);
Action add_stretch_command(CLI::App& app);
Action add_deflate_command(CLI::App& app);
Action add_generate_command(CLI::App& app);
Action add_md_command(CLI::App& app);
Action add_md_check_command(CLI::App& app);
Action add_sweep_command(CLI::App& app);
Action add_calibrate_command(CLI::App& app);

}  // namespace erythro::app
