// erythro sweep --scene FILE --out DIR: a sweep or a cell population (docs/sweeps.md) on
// dask.distributed. The driver is the Python module's erythro.sweep (each point runs the study
// in-process in a Dask worker); this command finds the interpreter and the package and hands over
// to it, so that `erythro sweep` is one documented command beside the others.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "app/figures.hpp"
#include "base/error.hpp"

namespace erythro::app {

namespace {
// The folder holding the erythro package: the build tree's (build/python beside build/erythro)
// or the installed one (<prefix>/lib/python3/dist-packages for <prefix>/bin/erythro); empty if
// neither has it (then python3 must find an installed erythro on its own path).
std::string package_folder() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return "";
  for (const auto& dir :
       {exe.parent_path() / "python", exe.parent_path() / ERYTHRO_PYTHON_FROM_BIN})
    if (std::filesystem::is_regular_file(dir / "erythro" / "sweep.py", ec))
      return std::filesystem::weakly_canonical(dir, ec).string();
  return "";
}
}  // namespace

Action add_sweep_command(CLI::App& app) {
  struct Options {
    std::string scene, out, scheduler;
    int workers = -1;
    bool resume = false, no_plot = false, quiet = false, dry_run = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "sweep",
      "A sweep or a cell population on dask.distributed (docs/sweeps.md): one study at every "
      "point of a grid, Latin hypercube or population; writes DIR/results.csv");
  cmd->add_option("--scene", o->scene, "the sweep scene (TOML, study = \"sweep\")")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "output folder (results.csv, sweep.json, points/<id>/)")
      ->required();
  cmd->add_option("--workers", o->workers,
                  "local worker processes [the scene's sweep.workers, else the cores; 0: every "
                  "point in the driver's process, no Dask]")
      ->check(CLI::Range(0, 4096));
  cmd->add_option("--scheduler", o->scheduler,
                  "address of a running Dask scheduler (tcp://host:8786) instead of a local "
                  "cluster");
  cmd->add_flag("--resume", o->resume, "skip the points already in DIR/results.csv");
  cmd->add_flag("--no-plot", o->no_plot, "no DIR/sweep.png");
  cmd->add_flag("--quiet", o->quiet, "no progress lines");
  cmd->add_flag("--dry-run", o->dry_run,
                "check the scene, print the sweep and its points as JSON, run nothing");
  return [o]() -> int {
    const std::string python = python_interpreter();
    std::vector<std::string> args = {python,   "-m",    "erythro.sweep", "--scene",
                                     o->scene, "--out", o->out};
    if (o->workers >= 0) args.insert(args.end(), {"--workers", std::to_string(o->workers)});
    if (!o->scheduler.empty()) args.insert(args.end(), {"--scheduler", o->scheduler});
    if (o->resume) args.push_back("--resume");
    if (o->no_plot) args.push_back("--no-plot");
    if (o->quiet) args.push_back("--quiet");
    if (o->dry_run) args.push_back("--dry-run");
    if (const std::string dir = package_folder(); !dir.empty()) {
      const char* old = std::getenv("PYTHONPATH");
      const std::string path = old && *old ? dir + ":" + old : dir;
      setenv("PYTHONPATH", path.c_str(), 1);
    } else {
      std::fprintf(stderr,
                   "erythro sweep: no erythro Python package beside this program (build/python, "
                   "or <prefix>/lib/python3/dist-packages; a build without the Python module, "
                   "such as the sanitizer build, has none): trying %s's own path\n",
                   python.c_str());
    }
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    // The driver takes over this process: its signals (SIGINT, SIGTERM) and exit code are the
    // command's.
    execvp(argv[0], argv.data());
    throw Error("sweep: cannot start " + python +
                " (the driver erythro.sweep runs in Python 3 "
                "with python3-distributed; scripts/setup.sh installs it)");
  };
}

}  // namespace erythro::app
