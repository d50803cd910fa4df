// Ten energy+gradient evaluations of the paper's 28,673-vertex network with one set of terms,
// for counting instructions, which unlike wall time are repeatable on a noisy machine:
//   valgrind --tool=callgrind --toggle-collect='*Energy::evaluate(*) const'
//       build/bench/energy_instructions all|wlc|plaquette|bending|eq15|volume|nobend|noload
// ("nobend": the paper's scene with bending off; "noload": without the tweezers' dead loads)
// (callgrind's "Collected" / 10 = instructions per evaluation; docs/performance.md). The
// pattern must not also match the OpenMP clone "... const [clone ._omp_fn.0]": a second match
// toggles collection off again.
#include <cstdio>
#include <string>

#include "core/energy.hpp"
#include "studies/network.hpp"

int main(int argc, char** argv) {
  using namespace erythro;
  const std::string which = argc > 1 ? argv[1] : "all";
  core::Parameters p;
  const bool scene = which == "all" || which == "nobend" || which == "noload";
  if (!scene)
    p.scale_wlc = p.scale_plaquette = p.scale_bending = p.scale_surface = p.scale_volume = 0;
  if (which == "wlc") p.scale_wlc = 1;
  if (which == "plaquette") p.scale_plaquette = 1;
  if (which == "bending" || which == "eq15") p.scale_bending = 1;
  if (which == "eq15") p.bending = core::BendingModel::eq15;
  if (which == "volume") p.scale_volume = 1;
  if (which == "nobend") p.scale_bending = 0;
  const mesh::Surface s = studies::paper_network(1);
  core::Energy e(s.topology, p, s.x,
                 scene && which != "noload" ? core::tweezers_loads(s.x, 100.0)
                                            : std::vector<core::PointLoad>{});
  e.set_threads(1);
  mesh::Points g;
  double sum = 0;
  for (int i = 0; i < 10; ++i) sum += e.evaluate(s.x, &g).total();
  std::printf("%s: 10 evaluations, total %.9g pN nm\n", which.c_str(), sum / 10);
  return 0;
}
