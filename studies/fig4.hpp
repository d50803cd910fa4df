#pragma once
// Paper Fig. 4 as one call: a network on the analytic biconcave surface (Eq. 14), relaxed with
// Eq. 4 and with Eq. 15 bending; how far each relaxed shape is from the surface and from the
// other, and the shear its triangles store.
#include <nlohmann/json.hpp>
#include <string>

#include "core/parameters.hpp"
#include "studies/mesh_units.hpp"
#include "studies/relax.hpp"
#include "studies/settings.hpp"

namespace erythro::studies {

// The settings of `erythro fig4` (docs/cli.md).
struct Fig4Settings {
  int level = 6;  // icosahedron level of the generated network
  int vertices = 28673;
  uint64_t seed = 1;
  std::string mesh;  // a network on the biconcave surface instead (e.g. erythro generate's)
  std::string solver = "newton";
};
const std::vector<Setting<Fig4Settings>>& fig4_settings();

struct Fig4Study {
  Fig4Settings settings;
  MeshUnits units;
  core::Parameters parameters;
  // Whether the reference was chosen: every link is stress-free at its length on the surface
  // (Reference::per_link, as the paper's network liquefied there is) unless it was.
  bool reference_chosen = false;
  Stopping stopping;
};

// Relaxes the network with both bending models; writes out/fig4.json, fig4_eq4.{ply,vtp} and
// fig4_eq15.{ply,vtp} (the distance to Eq. 14 per vertex) and returns fig4.json's content
// (`analytic`, `start`, `eq4`, `eq15`, `eq4_vs_eq15`, `network`). Throws erythro::Error for bad
// input, and when a relaxation ends without a verified minimum.
nlohmann::json run_fig4(const Fig4Study& study, const std::string& out, bool quiet = false);

}  // namespace erythro::studies
