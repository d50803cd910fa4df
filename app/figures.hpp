#pragma once
// Figures (PNG) of a study's outputs, drawn by scripts/plot.py (matplotlib) from the CSV and
// JSON files the study wrote; erythro itself writes only data.
#include <string>

namespace erythro::studies {}
namespace erythro::app {

using namespace erythro::studies;

// Debian's python3 (where python3-matplotlib, -numpy and -distributed install) before whatever
// python3 is on the PATH.
std::string python_interpreter();

// Runs `python3 scripts/plot.py <kind> <dir>` (/usr/bin/python3 if there: Debian's, with its
// python3-matplotlib). Figures are a convenience: if python3 or
// matplotlib is missing, or the script fails, this prints why on stderr and returns false; the
// study's data files are complete either way.
bool plot_figures(const std::string& kind, const std::string& dir);

}  // namespace erythro::app
