#pragma once
// erythro demo as one call: the paper's 28,673-vertex network on the Eq. 14 sphere (level-6
// icosahedron network, 12,289 vertices deleted at random, retriangulated), its energy by term
// with Eq. 4 and with Eq. 15 bending and the time of one energy+gradient evaluation, and the
// homogenized moduli of the parameter set.
#include <nlohmann/json.hpp>
#include <string>

#include "core/moduli.hpp"
#include "core/parameters.hpp"

namespace erythro::studies {

struct DemoStudy {
  uint64_t seed = 1;  // of the random decimation
  core::Parameters parameters;
};

struct DemoResult {
  nlohmann::json report;  // demo.json: network, energy_eq4, energy_eq15, moduli
  core::Moduli moduli;
};

// Writes out/network.{ply,vtp} (the force on each junction, -dF/dx, with the parameters'
// bending model) and out/demo.json; throws erythro::Error if `out` cannot be made.
DemoResult run_demo(const DemoStudy& study, const std::string& out);

}  // namespace erythro::studies
