#pragma once
// Cross-validation of CGMD (the paper's path) against quasi-static minimization, on the
// optical-tweezers stretch: at each force, from the same start (the network relaxed at F = 0,
// the load then switched on),
//   - Newton to the quasi-static equilibrium (the reference: diameters, energy, wall time);
//   - the damped CGMD run (Berendsen at T0 = 0) and FIRE, both MD-style minimizers: do they
//     reach Newton's minimum (same energy), and how long until the diameters are within
//     `accuracy` of Newton's for good (time to solution);
//   - thermal CGMD at 300 K (from the F = 0 shape, or from Newton's minimum): the time-averaged
//     diameters with their error bars (blocking) against
//     Newton's, i.e. what thermal fluctuations and the finite run change.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/parameters.hpp"
#include "mesh/surface.hpp"
#include "minimizers/cgmd.hpp"
#include "studies/md.hpp"
#include "studies/network.hpp"
#include "studies/settings.hpp"

namespace erythro::studies {

// The [md_check] table of a scene (docs/cli.md, `erythro md-check`).
struct MdCheckSettings : CgmdKeys {
  std::vector<double> forces_pN = {0, 50, 100, 200};
  double newton_residual_pN = 1e-6;  // RMS force residual of the reference
  double accuracy = 1e-3;            // relative accuracy of the diameters for the time to solution
  // The damped run and FIRE stop at this RMS force residual (pN), or at damped_max_steps.
  double damped_residual_pN = 1e-5;
  int64_t damped_max_steps = 400000;
  int64_t thermal_steps = 200000;  // per force
  // Where each thermal run starts: "unloaded", the F = 0 shape (the paper's way: the load
  // switched on in MD); "loaded", Newton's minimum at the force (MD then only has to thermalize
  // the fluctuations, which on large networks is far shorter than the approach).
  std::string thermal_start = "unloaded";
  // Of each thermal run, not averaged; unset: a quarter of thermal_steps.
  int64_t equilibration_steps = unset_value<int64_t>();
  bool plot = true;  // the figure (the program draws it)

  MdCheckSettings resolved() const;  // the unset equilibration given its value
};
const std::vector<Setting<MdCheckSettings>>& md_check_settings();

// The default network of md-check: the coarse-grained 1,793-vertex one (level 4), where the
// thermal runs take minutes.
NetworkSpec md_check_network();

// Everything an md-check run is: the network, the parameters (before coarse-graining), the
// [md_check] settings.
struct MdCheckStudy {
  NetworkSpec network = md_check_network();
  core::Parameters parameters;
  bool reference_chosen = false;  // else a generated network's reference is per-link
  MdCheckSettings settings;
  std::string scene;  // the scene file, if any (recorded in md_check.json)

  nlohmann::json to_json() const;  // the resolved settings, for --dry-run and md_check.json
};

// Builds the network (or takes `given`), coarse-grains the parameters where the rule says, runs
// md_check into `dir` and writes md_check.json (with the settings); returns its content.
// Progress on stderr unless `quiet`. Throws erythro::Error for bad settings or inputs (before
// any computation) or a run that fails.
nlohmann::json run_md_check(const MdCheckStudy& study, const std::string& dir, bool quiet = false,
                            const GivenStart* given = nullptr);

// Runs the check and writes into `dir`: md_check.csv (one row per force and method),
// md_check.json (everything, with the settings), and per force F<force>/ the thermal run's
// md.csv, md.json and final.ply (studies/md.hpp) and damped.csv (the damped run's and FIRE's
// approach: step, wall time, energy, residual, diameters). Returns md_check.json.
nlohmann::json md_check(const mesh::Surface& start, const mesh::Points& reference,
                        const core::Parameters& params, const MdCheckSettings& settings,
                        const std::string& dir, bool progress = true);

}  // namespace erythro::studies
