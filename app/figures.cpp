#include "app/figures.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace erythro::app {

namespace {
// ERYTHRO_PLOT_SCRIPT if set; else the installed copy beside the program
// (<prefix>/share/erythro/plot.py for <prefix>/bin/erythro); else the one of the source tree
// the program was built from.
std::string script_path() {
  if (const char* p = std::getenv("ERYTHRO_PLOT_SCRIPT")) return p;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed = exe.parent_path() / ERYTHRO_DATADIR_FROM_BIN / "plot.py";
    if (std::filesystem::is_regular_file(installed, ec)) return installed.string();
  }
  return ERYTHRO_SOURCE_DIR "/scripts/plot.py";
}

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
}  // namespace

std::string python_interpreter() {
  return std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
}

bool plot_figures(const std::string& kind, const std::string& dir) {
  const std::string script = script_path();
  if (!std::filesystem::is_regular_file(script)) {
    std::fprintf(stderr, "figures: skipped, %s not found (set ERYTHRO_PLOT_SCRIPT)\n",
                 script.c_str());
    return false;
  }
  if (std::system((python_interpreter() + " -c 'import matplotlib' >/dev/null 2>&1").c_str()) !=
      0) {
    std::fprintf(stderr,
                 "figures: skipped, python3 with matplotlib is missing (scripts/setup.sh installs "
                 "python3-matplotlib); the data files are complete\n");
    return false;
  }
  const std::string cmd =
      python_interpreter() + " " + quoted(script) + " " + kind + " " + quoted(dir);
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "figures: '%s' failed; the data files are complete\n", cmd.c_str());
    return false;
  }
  return true;
}

}  // namespace erythro::app
