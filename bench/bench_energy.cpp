// Energy + gradient of Eq. 1 on the paper's network sizes (docs/performance.md).
//   build/bench/bench_energy --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include "core/energy.hpp"
#include "core/link_table.hpp"
#include "core/units.hpp"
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

// The link term alone (value+gradient, one thread) with each link law (core/link_laws.hpp):
// 0 wlc (the fast path), 1 fene, 2 wlc_hardening, 3 tabulated (the WLC sampled on 1000 uniform
// intervals up to 0.95 Lmax).
void BM_LinkLaw(benchmark::State& state) {
  const mesh::Surface& s = network(kDecimated28673);
  core::Parameters p = core::Parameters::tweezers();
  p.scale_plaquette = p.scale_bending = p.scale_surface = p.scale_volume = 0;
  p.link_law = static_cast<core::LinkLaw>(state.range(0));
  if (p.link_law == core::LinkLaw::tabulated) {
    const core::kernels::Wlc w{core::units::kBT / p.p_nm, p.lmax_nm()};
    std::vector<double> e(1001), f(1001);
    for (int k = 0; k <= 1000; ++k) f[k] = w.tension(e[k] = 0.95 * p.lmax_nm() * k / 1000);
    p.link_table = std::make_shared<const core::LinkTable>(e, f, "sampled WLC");
  }
  core::Energy e(s.topology, p, s.x);
  e.set_threads(1);
  mesh::Points g;
  for (auto _ : state) benchmark::DoNotOptimize(e.evaluate(s.x, &g).value.data());
  state.SetLabel(std::string(core::to_string(p.link_law)) + " links only");
}
BENCHMARK(BM_LinkLaw)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
