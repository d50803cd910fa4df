#pragma once
// The optical-tweezers study as one call (paper Figs. 6-8): the force ramp on a network, once
// per bending model, compared with an experiment and, for two models, with each other (Fig. 7).
// The program's `stretch` command and the Python module call run_stretch.
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/parameters.hpp"
#include "studies/network.hpp"
#include "studies/relax.hpp"
#include "studies/settings.hpp"
#include "studies/tweezers.hpp"

namespace erythro::studies {

// The [stretch] table of a scene (docs/cli.md, `erythro stretch`).
struct StretchSettings {
  double force_max_pN = 200;
  int steps = 10;  // load steps after F = 0, evenly spaced
  std::vector<double> snapshots_pN;
  std::string solver = "newton";
  std::string experiment;  // tweezers data (CSV) to compare with; empty: none
  // One ramp per model, compared at the snapshot forces (Fig. 7); empty: the parameters' model.
  std::vector<std::string> bending_models;
  bool plot = true;  // figures (the program draws them; the study only writes data)
  // Parameters (p, k_bend, theta0, k_surface, k_volume, lmax_ratio, force) whose derivatives
  // of the diameters every step reports, by the implicit-function theorem, in
  // DIR/sensitivities.csv.
  std::vector<std::string> sensitivities;
};
const std::vector<Setting<StretchSettings>>& stretch_settings();

// Everything a stretch run is: the network, the parameters (before coarse-graining to the
// network), the [stretch] settings and how each relaxation stops.
struct StretchStudy {
  NetworkSpec network;
  core::Parameters parameters;
  // Whether the parameters' reference was chosen (flag or scene): a generated network is
  // stress-free where it starts (Reference::per_link) unless it was.
  bool reference_chosen = false;
  StretchSettings settings;
  Stopping stopping;
  std::string scene;  // the scene file, if any (recorded in tweezers.json)

  // The resolved settings, for --dry-run; reads the experiment file (a bad one fails here).
  nlohmann::json to_json() const;
};

struct StretchResult {
  mesh::Surface start;                              // the start network (unloaded)
  std::vector<std::string> models;                  // the bending models run, in order
  std::map<std::string, RampResult> ramps;          // by model (those done)
  std::map<std::string, nlohmann::json> summaries;  // tweezers.json of each model
  std::map<std::string, std::string> dirs;          // where each model's outputs went
  nlohmann::json comparison;                        // Fig. 7 (two models), else null
  bool converged = true;                            // every step of every ramp
  bool interrupted = false;                         // SIGINT or SIGTERM stopped a ramp
};

// Runs the ramp for each bending model into `out` (one subdirectory per model when there are
// two): tweezers.csv, tweezers.json, the checkpoint, snapshots and sections.csv, with
// experiment.csv when there is an experiment, and for two models bending_comparison.json and
// out/sections.csv. `resume` continues each model's checkpoint. Progress lines on stderr unless
// `quiet`. Throws erythro::Error for bad settings or inputs (before any computation).
// `given`: the start in memory instead of study.network's (which then names only its units and
// reference mesh).
StretchResult run_stretch(const StretchStudy& study, const std::string& out, bool resume = false,
                          bool quiet = false, const GivenStart* given = nullptr);

}  // namespace erythro::studies
