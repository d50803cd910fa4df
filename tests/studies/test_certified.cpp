// The certified ending in the studies (studies/relax.hpp, studies/observables.hpp): the error
// estimates a relaxation reports against its true error, measured from a tight reference run,
// and the accuracy rule that stops on them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/energy.hpp"
#include "studies/network.hpp"
#include "studies/observables.hpp"
#include "studies/relax.hpp"
#include "studies/tweezers.hpp"

using namespace erythro;

namespace {

struct Cell {
  studies::StartNetwork n;
  core::Parameters p;
  std::vector<core::PointLoad> unit;
};

// The paper's construction at icosahedron level 3 (642 junctions) on the biconcave surface,
// stress-free there, coarse-grained to the tweezers moduli.
const Cell& cell() {
  static const Cell c = [] {
    studies::NetworkSpec spec;
    spec.level = 3;
    spec.vertices = 642;
    Cell c{studies::make_network(spec), core::Parameters::tweezers(), {}};
    c.p.reference = core::Reference::per_link;
    c.p = c.p.coarse_grained(c.n.mean_link_nm);
    c.unit = core::tweezers_loads(c.n.surface.x, 1.0);
    return c;
  }();
  return c;
}

double estimate_of(const minimizers::Report& r, const std::string& name) {
  for (const auto& e : r.estimates)
    if (e.name == name) return e.error;
  ADD_FAILURE() << "no estimate of " << name;
  return 0;
}

}  // namespace

// The estimate is the change the next Newton correction would make: it predicts the true error
// in sign and size, the true error being the distance to the minimum the state belongs to (the
// cell has several metastable minima at 50 pN, as docs/performance.md notes; each solver's state
// is continued by Newton to 1e-10 pN for its own reference). Every solver stopped early on a
// residual of 1e-3 pN RMS (diameters off by 1e-6 to 2e-4 of their values): the ratio estimate /
// (minimum - value) lies within 0.8 to 1.25 for every diameter whose error is above rounding
// (measured: 1.000 to 3 digits; the issue asks for 0.3 to 3).
TEST(Certified, ErrorEstimatesPredictTheTrueError) {
  const Cell& c = cell();
  std::vector<core::PointLoad> loads = c.unit;
  for (auto& l : loads) l.force *= 50.0;
  const core::Energy energy(c.n.surface.topology, c.p, c.n.reference, loads);
  const studies::CellGoal goal(energy, studies::CellGoal::Set::tweezers, c.unit);
  auto run = [&](studies::SolverKind solver, minimizers::Globalization glob, double residual,
                 mesh::Points x) {
    studies::RelaxSettings s;
    s.solver = solver;
    s.globalization = glob;
    s.goal = &goal;
    studies::Stopping stop;
    stop.accuracy = 0;
    stop.residual_pN = residual;
    stop.apply_to(s);
    s.tolerances.max_iterations = 1000000;
    const minimizers::Report r = studies::relax(energy, x, s);
    EXPECT_TRUE(minimizers::converged(r)) << r.message;
    return std::tuple{r, studies::tweezers_diameters(x, c.unit), x};
  };
  int compared = 0;
  for (const auto& [solver, glob] :
       {std::pair{studies::SolverKind::lbfgs, minimizers::Globalization::trust_region},
        std::pair{studies::SolverKind::fire, minimizers::Globalization::trust_region},
        std::pair{studies::SolverKind::newton, minimizers::Globalization::levenberg_marquardt}}) {
    const auto [r, d, xr] = run(solver, glob, 1e-3, c.n.surface.x);
    const auto [rr, ref, xt] =
        run(studies::SolverKind::newton, minimizers::Globalization::trust_region, 1e-10, xr);
    for (const auto& [name, value, exact] :
         {std::tuple{"axial_um", d.axial_um, ref.axial_um},
          std::tuple{"transverse_um", d.transverse_um, ref.transverse_um}}) {
      const double truth = exact - value, est = estimate_of(r, name);
      std::printf("%s %s: value %.9f, error %.3e, estimate %.3e, ratio %.3f\n", r.solver.c_str(),
                  name, value, truth, est, est / truth);
      if (std::abs(truth) < 1e-9 * exact) continue;  // below the reference's own rounding
      EXPECT_GT(est / truth, 0.8) << r.solver << " " << name;
      EXPECT_LT(est / truth, 1.25) << r.solver << " " << name;
      ++compared;
    }
  }
  EXPECT_GE(compared, 3);
}

// --accuracy stops on the estimates: with the accuracy rule alone, each diameter is within the
// asked relative accuracy of its minimum (Newton from the state to 1e-10 pN), for Newton and for
// L-BFGS (whose residual the ending tightens until the estimates are met).
TEST(Certified, AccuracyRuleDeliversTheAskedAccuracy) {
  const Cell& c = cell();
  std::vector<core::PointLoad> loads = c.unit;
  for (auto& l : loads) l.force *= 100.0;
  const core::Energy energy(c.n.surface.topology, c.p, c.n.reference, loads);
  const studies::CellGoal goal(energy, studies::CellGoal::Set::tweezers, c.unit);
  auto run = [&](studies::SolverKind solver, studies::Stopping stop, mesh::Points& x) {
    studies::RelaxSettings s;
    s.solver = solver;
    s.goal = &goal;
    stop.apply_to(s);
    s.tolerances.max_iterations = 1000000;
    const minimizers::Report r = studies::relax(energy, x, s);
    EXPECT_TRUE(minimizers::converged(r)) << r.message;
    EXPECT_EQ(r.minimum, minimizers::Minimum::verified) << r.minimum_note;
    return studies::tweezers_diameters(x, c.unit);
  };
  studies::Stopping tight;
  tight.accuracy = 0;
  tight.residual_pN = 1e-10;
  for (double accuracy : {1e-3, 1e-5})
    for (const studies::SolverKind solver :
         {studies::SolverKind::newton, studies::SolverKind::lbfgs}) {
      studies::Stopping stop;
      stop.accuracy = accuracy;
      mesh::Points x = c.n.surface.x;
      const studies::Diameters d = run(solver, stop, x);
      // The minimum this state belongs to (the cell has metastable ones): Newton from it.
      const studies::Diameters ref = run(studies::SolverKind::newton, tight, x);
      EXPECT_LE(std::abs(d.axial_um / ref.axial_um - 1), accuracy) << studies::to_string(solver);
      EXPECT_LE(std::abs(d.transverse_um / ref.transverse_um - 1), accuracy)
          << studies::to_string(solver);
    }
}
