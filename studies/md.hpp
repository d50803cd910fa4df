#pragma once
// Thermal CGMD runs of a network (the paper's path, Eq. 13; minimizers/cgmd.hpp): sampling,
// time averages with error bars, progress, checkpoints and restarts.
#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/energy.hpp"
#include "minimizers/cgmd.hpp"
#include "studies/settings.hpp"

namespace erythro::studies {

// The mean of a correlated time series and its standard error by blocking (Flyvbjerg &
// Petersen, J. Chem. Phys. 91:461, 1989): the naive error of the means of blocks of 2^k
// samples grows with k until the blocks are longer than the correlation time and then levels
// off; the error is the largest over the levels that keep at least 16 blocks. `blocks`: how many
// samples the chosen block holds (a measure of the correlation time).
struct Average {
  double mean = 0, error = 0;
  int samples = 0, block = 1;
};
Average block_average(const std::vector<double>& values);

// One sample of a run, every sample_every steps.
struct MdSample {
  int64_t step = 0;
  double time_ns = 0, temperature_K = 0, energy_pN_nm = 0, kinetic_pN_nm = 0;
  double residual_rms_pN = 0;
  double axial_um = 0, transverse_um = 0;  // with tweezers loads
};

// The integrator's keys that `md` and `md-check` share (scene keys, flags; minimizers/cgmd.hpp):
// each study's settings derive from it, and its table entries are cgmd_key_settings<S>().
struct CgmdKeys {
  double temperature_K = 300;     // Berendsen target T0 (the paper's 300 K)
  double thermostat_steps = 300;  // Berendsen time constant tau in steps (the paper's 300)
  double mass_Da = 1e7;           // the paper's fictitious junction mass
  double dt_ns = 0;               // 0: the rule omega_dt / omega_max
  double omega_dt = 0.1;
  uint64_t velocity_seed = 1;
  int sample_every = 100;

  minimizers::CgmdSettings cgmd() const;  // with the initial temperature T0
};

template <class S>
std::vector<Setting<S>> cgmd_key_settings() {
  ERYTHRO_SETTINGS_TABLE(return {
      {.key = "temperature_K",
       .flag = "--temperature",
       .member = &S::temperature_K,
       .unit = "K",
       .help = "thermostat temperature T0; 0: a damped run to a minimum",
       .lo = 0},
      {.key = "thermostat_steps",
       .flag = "--thermostat-steps",
       .member = &S::thermostat_steps,
       .unit = "",
       .help = "Berendsen time constant in steps; 0: no thermostat (NVE)",
       .lo = 0},
      {.key = "mass_Da",
       .flag = "--mass",
       .member = &S::mass_Da,
       .unit = "Da",
       .help = "fictitious junction mass",
       .lo = 0,
       .lo_open = true},
      {.key = "dt_ns",
       .flag = "--dt",
       .member = &S::dt_ns,
       .unit = "ns",
       .help = "time step; 0: the rule omega_dt / omega_max (the stiffest mode at the start)",
       .lo = 0},
      {.key = "omega_dt",
       .flag = "--omega-dt",
       .member = &S::omega_dt,
       .unit = "",
       .help = "the time step rule's omega_max dt (the integrator is unstable beyond 0.32)",
       .lo = 0,
       .lo_open = true,
       .hi = 0.3},
      {.key = "velocity_seed",
       .flag = "--velocity-seed",
       .member = &S::velocity_seed,
       .unit = "",
       .help = "seed of the Maxwell-Boltzmann start velocities"},
      {.key = "sample_every",
       .flag = "--sample-every",
       .member = &S::sample_every,
       .unit = "",
       .help = "steps between samples (rows of md.csv)",
       .lo = 1,
       .hi = 1e9},
  };)
}

struct MdRunSettings {
  minimizers::CgmdSettings cgmd;
  int64_t steps = 10000;             // total steps of the run (a resumed run counts the old ones)
  int sample_every = 100;            // steps between samples (rows of md.csv)
  int64_t checkpoint_every = 10000;  // steps between checkpoints (and md.csv rewrites)
  // Samples from this step on enter the averages; < 0: the second half of the run.
  int64_t equilibration_steps = -1;
  // The N+ and N- vertices whose tweezers diameters are sampled (the sign of each force's x
  // component tells them apart); empty: the energy's loads, if any.
  std::vector<core::PointLoad> diameter_loads;
  bool progress = true;  // a line on stderr every progress_every_s seconds
  double progress_every_s = 10;
};

struct MdResult {
  std::vector<MdSample> samples;
  nlohmann::json summary;  // md.json
  bool completed = false;  // all steps done
  bool interrupted = false;
  std::string failure;  // why the run stopped early (the integrator's message), if it did
  Eigen::VectorXd x;    // positions at the end
  // The time-averaged positions over the samples after equilibration (the mean shape, whose
  // diameters are free of the fluctuations' bias on a largest distance); empty if none.
  Eigen::VectorXd mean_x;
};

// Runs (or, with `resume` and DIR/md.checkpoint present, continues) CGMD from x0 on `energy`
// and writes into `dir`:
//   md.csv        one row per sample: step, time_ns, temperature_K, energy_pN_nm (the potential,
//                 Eq. 1 with the loads' work), kinetic_pN_nm, total_pN_nm, residual_rms_pN, and
//                 with tweezers loads (or diameter_loads) axial_um, transverse_um (Diameters of
//                 studies/tweezers.hpp);
//   md.json       the settings, the time step and the stiffest mode, the averages with their
//                 errors over the samples after equilibration, wall time, how the run ended;
//   md.checkpoint the integrator state and the samples (binary), to resume from;
//   final.ply     the positions at the end;
//   mean.ply      the time-averaged positions after equilibration (the mean shape).
// Without loads the cell turns freely (rotational diffusion); each sample is then turned back
// onto the start (Kabsch) before its diameters are measured and it enters the mean shape. Under
// tweezers loads along x only turns about x are free; they are undone for the mean shape.
// Each is written atomically; md.csv and the checkpoint every checkpoint_every steps and at the
// end, so an interrupted run (SIGINT/SIGTERM, studies/interrupt.hpp) keeps its steps. The
// `fingerprint` (the run's settings, without the step count) goes into the checkpoint; a resume
// with a different one is refused. A resumed run continues the same trajectory bit for bit.
MdResult run_md(const core::Energy& energy, const mesh::Surface& start, const MdRunSettings& s,
                const std::string& dir, bool resume, const nlohmann::json& fingerprint);

}  // namespace erythro::studies
