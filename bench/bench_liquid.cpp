// The liquefied-network generator's inner loops at the paper's sizes (docs/performance.md):
// one Langevin step of the Lennard-Jones liquid (28,673 particles) and of the Stillinger-Weber
// liquid (24,372), and one Delaunay flip pass over the network.
//   build/bench/bench_liquid --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include <cmath>

#include "mesh/flips.hpp"
#include "mesh/generators.hpp"
#include "mesh/liquid.hpp"

namespace {

using namespace erythro::mesh;

// The paper's start at R = 3.27 um: level-6 icosahedron, 12,289 deleted (and `extra` more).
Surface start(int extra) {
  Surface s = decimate(icosphere(6, 3270), 12289, 1);
  if (extra > 0) s = decimate(s, extra, 2);
  return s;
}

void BM_LiquidStep(benchmark::State& state) {
  const bool sw = state.range(0) == 1;
  const Surface s = start(sw ? 4301 : 0);
  LiquidPotential p = LiquidPotential::lennard_jones(75.0);
  if (sw) {
    p.kind = LiquidKind::stillinger_weber;
    p.sw_theta0_deg = 90;
    p.sw_lambda = 50;
  }
  const Eq14ParticleSurface sphere(Eq14Surface::sphere());
  Liquid liquid(s.x, p, 1);
  LangevinSettings dyn;
  dyn.kT = sw ? 0.3 : 2.0;
  dyn.dt = sw ? 0.003 : 0.005;
  liquid.place_on(sphere, dyn.kT);
  for (int i = 0; i < 50; ++i) liquid.step(sphere, dyn);  // past the start-up
  for (auto _ : state) liquid.step(sphere, dyn);
  state.SetLabel(std::to_string(liquid.size()) + (sw ? " SW particles" : " LJ particles"));
}
BENCHMARK(BM_LiquidStep)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FlipPass(benchmark::State& state) {
  // A Delaunay network after the particles moved a little: flips to restore it (on copies).
  Surface s = start(0);
  const Eq14ParticleSurface sphere(Eq14Surface::sphere());
  Liquid liquid(s.x, LiquidPotential::lennard_jones(75.0), 1);
  liquid.place_on(sphere, 2.0);
  LangevinSettings dyn;
  dyn.kT = 2.0;
  for (int i = 0; i < 10; ++i) liquid.step(sphere, dyn);
  const FlipMesh before(s.topology);
  long flips = 0;
  for (auto _ : state) {
    FlipMesh m = before;
    flips = m.flip_to_delaunay(liquid.positions(), FlipCriterion::projected_sphere);
  }
  state.SetLabel(std::to_string(flips) + " flips");
}
BENCHMARK(BM_FlipPass)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
