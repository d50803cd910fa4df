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

namespace erythro::studies {

struct MdCheckSettings {
  std::vector<double> forces_pN = {0, 50, 100, 200};
  double newton_residual_pN = 1e-6;  // RMS force residual of the reference
  double accuracy = 1e-3;            // relative accuracy of the diameters for the time to solution
  // The damped run and FIRE stop at this RMS force residual (pN), or at damped_max_steps.
  double damped_residual_pN = 1e-5;
  int64_t damped_max_steps = 400000;
  int64_t thermal_steps = 200000;  // per force
  // Where each thermal run starts: false, the F = 0 shape (the paper's way: the load switched on
  // in MD); true, Newton's minimum at the force (MD then only has to thermalize the
  // fluctuations, which on large networks is far shorter than the approach).
  bool thermal_from_newton = false;
  int64_t equilibration_steps = 50000;  // of each thermal run, not averaged (the command: 1/4)
  int sample_every = 100;               // steps between samples of every run
  minimizers::CgmdSettings cgmd;        // mass, thermostat, time step rule, seed (T0 = 300 K)
  bool progress = true;
};

// Runs the check and writes into `dir`: md_check.csv (one row per force and method),
// md_check.json (everything, with the settings), and per force F<force>/ the thermal run's
// md.csv, md.json and final.ply (studies/md.hpp) and damped.csv (the damped run's and FIRE's
// approach: step, wall time, energy, residual, diameters). Returns md_check.json.
nlohmann::json md_check(const mesh::Surface& start, const mesh::Points& reference,
                        const core::Parameters& params, const MdCheckSettings& settings,
                        const std::string& dir);

}  // namespace erythro::studies
