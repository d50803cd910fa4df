#pragma once
// The liquefied network generator (paper, "Cytoskeleton structure generation"): a liquid of
// fictitious particles on a surface is heated until it melts, held above the melting point
// while the surface takes its final shape (the sphere shrinking 3.98 -> 3.27 um, or the
// sphere -> biconcave morph of Eq. 14), and quenched to its inherent structure. The network is
// the surface Delaunay triangulation of the particles, kept current by edge flips throughout.
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mesh/flips.hpp"
#include "mesh/liquid.hpp"

namespace erythro::mesh {

// The surface at a point of the run: progress 0 at the start, 1 from `transform_steps` on.
using SurfaceSchedule = std::function<std::shared_ptr<const ParticleSurface>(double progress)>;

struct LiquefySchedule {
  SurfaceSchedule surface;
  long transform_steps = 20000;  // the surface changes linearly over these steps
  // Heating: stages of `stage_steps` at kT_start, kT_start + kT_step, ... until the liquid melts
  // (mean-squared displacement growing linearly in time: log-log slope over the second half of
  // a stage's time window >= melt_slope, and at least melt_msd_a0sq lattice spacings squared),
  // or kT_max (an error: it never melted). Only stages ending on the final surface (step >=
  // transform_steps) can detect melting.
  double kT_start = 0.2, kT_step = 0.2, kT_max = 20;
  long stage_steps = 2000;
  double melt_slope = 0.8, melt_msd_a0sq = 0.5;
  bool detect_melting = true;  // false: no search, the liquid runs at kT_start throughout
  // Then at hold_factor x the melting temperature for at least `equilibrate_steps` and until the
  // surface has reached its final shape.
  double hold_factor = 1.0;
  long equilibrate_steps = 10000;
  double lattice_constant_nm = 75;  // a0, the unit of the melting criterion
  LangevinSettings dynamics;
  QuenchSettings quench;
  int flip_every = 10;  // steps between Delaunay flip passes
  // The Delaunay criterion of the flips: projected_sphere reproduces CGAL's triangulation on the
  // sphere; angles is the surface's own (3-D) Delaunay property, for any other shape.
  FlipCriterion criterion = FlipCriterion::projected_sphere;
};

// One line of the run's log: a heating stage or a block of the equilibration.
struct LiquefyStage {
  std::string phase;  // "heat", "equilibrate", "quench"
  long step = 0;
  double kT = 0, temperature = 0, energy_per_particle = 0;
  double msd_a0sq = 0, msd_slope = 0;
  double degree6_percent = 0;  // share of degree-6 vertices of the current triangulation
  double max_force = 0;        // quench: the largest tangential force so far (epsilon/sigma)
  long flips = 0;
  double wall_s = 0;
};

struct LiquefyResult {
  Surface network;     // quenched positions + their Delaunay triangulation
  Points thermal;      // the positions just before the quench (a configurational snapshot)
  double kT_melt = 0;  // the temperature at which melting was detected (or kT_start)
  double kT_hold = 0;
  long steps = 0;
  long flips = 0;            // edge flips done during the run
  int retriangulations = 0;  // full Delaunay rebuilds after a fold (star-shaped surfaces)
  QuenchReport quench;
  std::vector<LiquefyStage> stages;
  double wall_s = 0;
};

using LiquefyProgress = std::function<void(const LiquefyStage&)>;

// Runs the generator from the particles of `start` (positions and a triangulation of them).
// Throws erythro::Error if the liquid never melts below kT_max or the quench fails.
LiquefyResult liquefy(const Surface& start, const LiquidPotential& potential,
                      const LiquefySchedule& schedule, uint64_t seed,
                      const LiquefyProgress& progress = {});

}  // namespace erythro::mesh
