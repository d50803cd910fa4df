// Energy + gradient of Eq. 1 on the paper's network sizes (docs/performance.md).
//   build/bench/bench_energy --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include "core/energy.hpp"
#include "mesh/generators.hpp"
#include "studies/network.hpp"

using namespace erythro;

namespace {

enum Net { kDecimated28673 = 0, kIcosphere40962 = 1, kDecimatedUnordered = 2 };

const mesh::Surface& network(int which) {
  static const mesh::Surface decimated = studies::paper_network(1);
  static const mesh::Surface icosphere = mesh::reorder_for_locality(mesh::icosphere(6, 3270.0));
  static const mesh::Surface unordered = mesh::decimate(mesh::icosphere(6, 3270.0), 12289, 1);
  return which == kDecimated28673 ? decimated : which == kIcosphere40962 ? icosphere : unordered;
}

const char* name(int which) {
  static const char* names[] = {"decimated_28673", "icosphere_40962", "decimated_28673_unordered"};
  return names[which];
}

// args: network, threads, gradient (0/1)
void BM_Energy(benchmark::State& state) {
  const mesh::Surface& s = network(state.range(0));
  core::Energy e(s.topology, core::Parameters::tweezers(), s.x, core::tweezers_loads(s.x, 100.0));
  e.set_threads(state.range(1));
  const bool grad = state.range(2) != 0;
  mesh::Points g;
  for (auto _ : state) {
    const auto t = e.evaluate(s.x, grad ? &g : nullptr);
    benchmark::DoNotOptimize(t.value.data());
  }
  state.SetLabel(std::string(name(state.range(0))) + (grad ? " value+gradient" : " value"));
}
BENCHMARK(BM_Energy)
    ->ArgsProduct({{kDecimated28673, kIcosphere40962, kDecimatedUnordered}, {1, 2}, {1}})
    ->Args({kDecimated28673, 1, 0})
    ->Args({kDecimated28673, 2, 0})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

// One term at a time (value+gradient, one thread): what each costs, and that an inactive term
// costs nothing.
void BM_Term(benchmark::State& state) {
  const mesh::Surface& s = network(kDecimated28673);
  core::Parameters p = core::Parameters::tweezers();
  const int term = state.range(0);
  p.scale_wlc = term == 0 || term == 6;
  p.scale_plaquette = term == 1 || term == 6;
  p.scale_bending = term == 2 || term == 3 || term == 6;
  p.scale_surface = term == 4 || term == 6;
  p.scale_volume = term == 5 || term == 6;
  if (term == 3) p.bending = core::BendingModel::eq15;
  core::Energy e(s.topology, p, s.x);
  e.set_threads(1);
  mesh::Points g;
  for (auto _ : state) benchmark::DoNotOptimize(e.evaluate(s.x, &g).value.data());
  static const char* labels[] = {"wlc only",          "plaquette only", "bending eq4 only",
                                 "bending eq15 only", "surface only",   "volume only",
                                 "all but loads"};
  state.SetLabel(labels[term]);
}
BENCHMARK(BM_Term)->DenseRange(0, 6)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
