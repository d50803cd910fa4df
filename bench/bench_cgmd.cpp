// A CGMD step (Gear predictor-corrector + Berendsen, minimizers/cgmd.hpp) and a FIRE step on the
// paper's network under the 100 pN tweezers load, against the gradient evaluation they are built
// on (docs/performance.md):
//   build/bench/bench_cgmd --benchmark_repetitions=3 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include "core/energy.hpp"
#include "minimizers/cgmd.hpp"
#include "minimizers/fire.hpp"
#include "studies/network.hpp"

using namespace erythro;

namespace {

struct Setup {
  mesh::Surface s = studies::paper_network(1);
  core::Energy energy{s.topology, core::Parameters::tweezers(), s.x,
                      core::tweezers_loads(s.x, 100.0)};
  minimizers::EnergyProblem problem{energy};
};
Setup& setup() {
  static Setup s;
  return s;
}

// args: threads
void BM_Gradient(benchmark::State& state) {
  Setup& s = setup();
  s.energy.set_threads(state.range(0));
  const Eigen::VectorXd x = minimizers::flat(s.s.x);
  Eigen::VectorXd g;
  for (auto _ : state) benchmark::DoNotOptimize(s.problem.value(x, &g));
  state.SetLabel("value+gradient, 28673");
}

void BM_CgmdStep(benchmark::State& state) {
  Setup& s = setup();
  s.energy.set_threads(state.range(0));
  minimizers::Cgmd md(s.problem, minimizers::flat(s.s.x), minimizers::CgmdSettings{});
  for (auto _ : state)
    if (!md.step()) state.SkipWithError(md.failure().c_str());
  state.SetLabel("Gear + Berendsen, 28673");
}

void BM_FireStep(benchmark::State& state) {
  Setup& s = setup();
  s.energy.set_threads(state.range(0));
  Eigen::VectorXd x = minimizers::flat(s.s.x);
  minimizers::FireOptions o;
  o.dt_ns = 0.09;  // skip the Lanczos time-step estimate: only the steps are timed
  o.tolerances.residual_rms_pN = 0;
  o.tolerances.max_iterations = 100;
  for (auto _ : state) benchmark::DoNotOptimize(minimizers::fire(s.problem, x, o).energy);
  state.SetItemsProcessed(state.iterations() * 100);
  state.SetLabel("100 FIRE steps, 28673");
}

void BM_TimeStepRule(benchmark::State& state) {
  Setup& s = setup();
  s.energy.set_threads(state.range(0));
  const Eigen::VectorXd x = minimizers::flat(s.s.x);
  for (auto _ : state)
    benchmark::DoNotOptimize(minimizers::largest_hessian_eigenvalue(s.problem, x));
  state.SetLabel("Lanczos lambda_max of the Hessian, 28673");
}

}  // namespace

BENCHMARK(BM_Gradient)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CgmdStep)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FireStep)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TimeStepRule)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
