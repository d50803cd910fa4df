#pragma once
// FIRE, the fast inertial relaxation engine (Bitzek, Koskinen, Gahler, Moseler & Gumbsch,
// Phys. Rev. Lett. 97:170201, 2006, with the FIRE 2.0 details of Guenole et al., Comput. Mater.
// Sci. 175:109584, 2020): damped molecular dynamics that minimizes. It is the CGMD integrator's
// zero-temperature counterpart among the minimizers: the junctions keep the fictitious mass and
// the start time step of the CGMD rule (minimizers/cgmd.hpp), the velocity is mixed towards the
// force, v <- (1 - alpha) v + alpha |v| F/|F|, and the time step grows while the power F . v
// stays positive and is cut (and the motion stopped, half a step back) when it turns negative.
// Semi-implicit Euler steps; a step that would leave the energy's domain (a link at Lmax, a
// plaquette turned over) is refused like an uphill one.
#include <functional>

#include "minimizers/cgmd.hpp"
#include "minimizers/problem.hpp"
#include "minimizers/solver.hpp"

namespace erythro::minimizers {

struct FireOptions {
  // Converged on the force residual. energy_rel, if > 0, compares the energy every 100
  // iterations (a single FIRE step changes it too little to judge). max_iterations counts steps.
  Tolerances tolerances;
  double mass_Da = 1e7;
  double dt_ns = 0;       // start time step; 0: the CGMD rule, omega_dt / omega_max
  double omega_dt = 0.1;  // ... its omega_max dt
  double dt_max_factor = 10, dt_min_factor = 0.02;  // bounds of dt, relative to the start
  int delay = 20;                                   // steps after a reset before dt may grow
  double grow = 1.1, shrink = 0.5;
  double alpha_start = 0.25, alpha_shrink = 0.99;
  ProgressCallback progress;  // every `progress_every` steps
  int progress_every = 1000;
  // Called with the positions every `observe_every` steps (0: never), e.g. to follow an
  // observable on the way to the minimum.
  std::function<void(int step, const Eigen::VectorXd& x)> observe;
  int observe_every = 0;
};

Report fire(const Problem& problem, Eigen::VectorXd& x, const FireOptions& options = {});

}  // namespace erythro::minimizers
