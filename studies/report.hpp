#pragma once
// JSON reports shared by the subcommands. The key names are a stable interface: scripts read
// them (docs/cli.md).
#include <nlohmann/json.hpp>
#include <ostream>

#include "core/energy.hpp"
#include "core/moduli.hpp"
#include "mesh/surface.hpp"

namespace erythro::studies {

// {"wlc", "plaquette", "bending", "surface", "volume", "load", "total"} in pN nm.
nlohmann::json energy_json(const core::EnergyTerms& e);
// {"vertices", "links", "triangles", "hinges"}
nlohmann::json counts_json(const mesh::Topology& t);
// Percent of vertices by degree, keyed by the degree: {"4": 6.2, "5": 31.7, ...}.
nlohmann::json degree_histogram_json(const mesh::Topology& t);

// Per-vertex force magnitudes |dF/dx_n| (pN): root mean square and maximum.
struct ForceResidual {
  double rms_pN, max_pN;
};
ForceResidual force_residual(const mesh::Points& gradient);

// The whole `erythro energy` report of a network at positions x (see docs/cli.md). Throws
// erythro::Error naming the offending element if x is outside the energy's domain.
nlohmann::json energy_report(const core::Energy& energy, const mesh::Points& x,
                             mesh::Points* gradient_out = nullptr);

// {"mu_uN_per_m": {"measured": x, "closed_form": y}, "K_uN_per_m", "E_uN_per_m", "nu",
//  "kappa_J", "kappa_c_J", "kappa_g_J"}
nlohmann::json moduli_json(const core::Moduli& m);
void print_moduli_table(std::ostream& os, const core::Moduli& m);

}  // namespace erythro::studies
