#pragma once
// Relaxing one network file to its equilibrium shape, as one call (the program's `relax`
// command and the Python module's relax): read, check the scale and the domain, relax with the
// certified ending, write relaxed.ply, relaxed.vtp and summary.json.
#include <nlohmann/json.hpp>
#include <string>

#include "core/parameters.hpp"
#include "minimizers/solver.hpp"
#include "studies/mesh_units.hpp"
#include "studies/network.hpp"
#include "studies/relax.hpp"
#include "studies/settings.hpp"

namespace erythro::studies {

// The settings of a relaxation beyond the stopping rule (docs/cli.md, `erythro relax`).
struct RelaxRunSettings {
  double tweezers_force_pN = 0;  // total optical-tweezers force on the 5% at each end along x
  std::string solver = "newton";
  std::string newton = "trust-region";  // or levenberg-marquardt
  double residual_max_pN = std::numeric_limits<double>::infinity();
  double energy_rel = 0;
  int max_iterations = 10000;
  double time_limit_s = std::numeric_limits<double>::infinity();
  int lbfgs_memory = 10;
  // Parameters whose derivatives of the shape's observables summary.json reports, by the
  // implicit-function theorem (minimizers/sensitivity.hpp); "force" needs tweezers_force_pN.
  std::vector<std::string> sensitivities;
};
const std::vector<Setting<RelaxRunSettings>>& relax_run_settings();

struct RelaxStudy {
  std::string mesh;            // the network file
  std::string reference_mesh;  // the reference geometry [the mesh itself]
  MeshUnits units;
  core::Parameters parameters;
  RelaxRunSettings settings;
  Stopping stopping;
};

struct RelaxOutcome {
  minimizers::Report report;
  nlohmann::json summary;  // summary.json
  mesh::Surface relaxed;
  mesh::Points force;  // -gradient at the end, pN per vertex (relaxed.vtp's force_pN)
  bool self_intersecting = false;
  // dx/d theta of every junction per unit of each sensitivity's flag, at a verified minimum
  // (relaxed.vtp's dx_d<name>, nm per unit).
  std::vector<std::pair<std::string, mesh::Points>> tangents;
};

// Relaxes study.mesh and writes out/relaxed.ply, relaxed.vtp (with the force per vertex) and
// summary.json; `out` empty: writes nothing. Progress lines on stderr unless `quiet`. Throws
// erythro::Error for bad input (before any computation).
RelaxOutcome run_relax(const RelaxStudy& study, const std::string& out, bool quiet = false);

// The same on a network already in memory (`in`: surface, reference and loads; study.mesh and
// study.reference_mesh only name them in messages), writing nothing. `coarse_grain`: the
// parameters are coarse-grained to the network's mean link first. `stop`, if set, is polled
// between iterations (RelaxSettings::stop; RelaxStopped is thrown).
RelaxOutcome relax_network(NetworkInput in, const RelaxStudy& study, bool coarse_grain, bool quiet,
                           std::function<bool()> stop = {});

}  // namespace erythro::studies
