// Numerical stress tests, the fast ones (bench/stress_study runs the rest; docs/validation.md has
// the table): each case converges to the answer the physics requires, or stops or is refused
// with a specific reason. Never NaN, never a silent wrong answer. The cell is the paper's
// construction at icosahedron level 3 (642 vertices), coarse-grained, stress-free on its shape.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "base/error.hpp"
#include "core/energy.hpp"
#include "studies/network.hpp"
#include "studies/relax.hpp"
#include "studies/tweezers.hpp"

using namespace erythro;

namespace {

struct Cell {
  studies::StartNetwork n;
  core::Parameters p;
};

Cell cell(const std::string& shape, core::Parameters p = core::Parameters::tweezers()) {
  studies::NetworkSpec spec;
  spec.level = 3;
  spec.vertices = 642;
  spec.shape = shape;
  Cell c{studies::make_network(spec), p};
  c.p.reference = core::Reference::per_link;
  c.p = c.p.coarse_grained(c.n.mean_link_nm);
  return c;
}

std::vector<core::PointLoad> loads(const mesh::Points& start, double F) {
  return core::tweezers_loads(start, F);
}

// Relaxes x to 1e-7 pN RMS with Newton (1e-5 with L-BFGS, whose energy-based line search
// rounding stops near 1e-6 here); the result must be finite whatever the outcome.
minimizers::Report relax(const Cell& c, mesh::Points& x, const std::vector<core::PointLoad>& l = {},
                         studies::SolverKind solver = studies::SolverKind::newton) {
  const core::Energy e(c.n.surface.topology, c.p, c.n.reference, l);
  studies::RelaxSettings rs;
  rs.solver = solver;
  rs.tolerances.residual_rms_pN = solver == studies::SolverKind::lbfgs ? 1e-5 : 1e-7;
  rs.tolerances.max_iterations = 200000;
  const minimizers::Report r = studies::relax(e, x, rs);
  EXPECT_TRUE(x.allFinite());
  if (r.stop != minimizers::StopReason::infeasible_start) {
    EXPECT_TRUE(std::isfinite(r.energy)) << r.message;
  }
  return r;
}

double energy(const Cell& c, const mesh::Points& x) {
  return core::Energy(c.n.surface.topology, c.p, c.n.reference).evaluate(x).total();
}

double max_link_ratio(const Cell& c, const mesh::Points& x) {
  const core::Energy e(c.n.surface.topology, c.p, c.n.reference);
  double r = 0;
  const auto& links = c.n.surface.topology.links();
  for (int i = 0; i < static_cast<int>(links.size()); ++i)
    r = std::max(r, (x.col(links[i][0]) - x.col(links[i][1])).norm() / e.link_lmax(i));
  return r;
}

}  // namespace

// 400 pN, twice the paper's largest force, in 50 pN steps: every step converges, the cell keeps
// lengthening, and no link reaches Lmax (the WLC's stiffening carries the load).
TEST(Stress, LoadsTo400pNConvergeBelowLmax) {
  const Cell c = cell("biconcave");
  mesh::Points x = c.n.surface.x;
  const auto unit = loads(c.n.surface.x, 1.0);
  double last = 0;
  for (double F = 0; F <= 400; F += 50) {
    const auto r = relax(c, x, loads(c.n.surface.x, F));
    ASSERT_TRUE(minimizers::converged(r)) << "F = " << F << ": " << r.message;
    const double axial = studies::tweezers_diameters(x, unit).axial_um;
    EXPECT_GT(axial, last) << "F = " << F;
    last = axial;
  }
  const double ratio = max_link_ratio(c, x);
  EXPECT_GT(ratio, 0.5);  // the loaded links are far into the WLC's stiff range
  EXPECT_LT(ratio, 1.0);
}

// A start whose links are at 99.4% of Lmax relaxes back to the same minimum as the unstretched
// start; one beyond Lmax is refused, naming the link and Lmax.
TEST(Stress, LinksNearLmaxRelaxBackAndBeyondAreRefused) {
  const Cell c = cell("sphere");
  mesh::Points base = c.n.surface.x;
  ASSERT_TRUE(minimizers::converged(relax(c, base)));
  const Eigen::Vector3d centre = base.rowwise().mean();
  mesh::Points x = (3.15 * (c.n.surface.x.colwise() - centre)).colwise() + centre;
  EXPECT_GT(max_link_ratio(c, x), 0.99);
  const auto r = relax(c, x);
  ASSERT_TRUE(minimizers::converged(r)) << r.message;
  EXPECT_NEAR(energy(c, x) / energy(c, base), 1.0, 1e-9);

  mesh::Points beyond = (3.2 * (c.n.surface.x.colwise() - centre)).colwise() + centre;
  const auto rb = relax(c, beyond);
  EXPECT_EQ(rb.stop, minimizers::StopReason::infeasible_start);
  EXPECT_NE(rb.message.find("Lmax"), std::string::npos) << rb.message;
}

// A triangle squashed to 1e-8 of its area in the start relaxes back to the clean minimum; one
// degenerate (to rounding) in the reference geometry is refused: its stress-free C_q would be
// rounding noise and its first forces 1e13 pN.
TEST(Stress, DegenerateTriangles) {
  Cell c = cell("sphere");
  mesh::Points base = c.n.surface.x;
  ASSERT_TRUE(minimizers::converged(relax(c, base)));
  const auto tri = c.n.surface.topology.triangles()[5];
  auto squash = [&](mesh::Points& y, double eps) {
    const Eigen::Vector3d m = 0.5 * (y.col(tri[0]) + y.col(tri[1]));
    y.col(tri[2]) = m + eps * (y.col(tri[2]) - m);
  };
  mesh::Points x = base;
  squash(x, 1e-8);
  const auto r = relax(c, x);
  ASSERT_TRUE(minimizers::converged(r)) << r.message;
  EXPECT_NEAR(energy(c, x) / energy(c, base), 1.0, 1e-9);

  squash(c.n.reference, 0.0);
  try {
    const core::Energy e(c.n.surface.topology, c.p, c.n.reference);
    FAIL() << "a degenerate reference triangle was accepted";
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("triangle 5"), std::string::npos) << err.what();
    EXPECT_NE(std::string(err.what()).find("degenerate"), std::string::npos) << err.what();
  }
}

// A random displacement of 0.2 L0 per coordinate (about 60% of the links change by more than
// 10%): Newton and L-BFGS both find the sphere's minimum again.
TEST(Stress, LargePerturbationsReturnToTheMinimum) {
  const Cell c = cell("sphere");
  mesh::Points base = c.n.surface.x;
  ASSERT_TRUE(minimizers::converged(relax(c, base)));
  for (auto solver : {studies::SolverKind::newton, studies::SolverKind::lbfgs}) {
    std::mt19937_64 rng(3);
    std::normal_distribution<double> normal(0, 0.2 * c.p.L0_nm);
    mesh::Points x = base;
    for (int i = 0; i < x.size(); ++i) x.data()[i] += normal(rng);
    const auto r = relax(c, x, {}, solver);
    ASSERT_TRUE(minimizers::converged(r)) << studies::to_string(solver) << ": " << r.message;
    EXPECT_NEAR(energy(c, x) / energy(c, base), 1.0, 1e-9) << studies::to_string(solver);
  }
}

// Very stiff and very soft moduli, 1/200 to 50x the paper's bending and 1/100 to 100x its
// constraint prefactors: 200 pN in 4 steps converges with each, and a constraint holds the
// tighter the stiffer its prefactor.
double stretched_constraint_error(double core::Parameters::*field, double value) {
  core::Parameters p = core::Parameters::tweezers();
  p.*field = value;
  const Cell c = cell("biconcave", p);
  mesh::Points x = c.n.surface.x;
  for (double F : {0.0, 50.0, 100.0, 150.0, 200.0}) {
    const auto r = relax(c, x, loads(c.n.surface.x, F));
    EXPECT_TRUE(minimizers::converged(r))
        << "value " << value << ", F = " << F << ": " << r.message;
  }
  const core::Energy e(c.n.surface.topology, c.p, c.n.reference);
  return field == &core::Parameters::k_volume
             ? std::abs(mesh::enclosed_volume(c.n.surface.topology, x) / e.volume_desired() - 1)
             : std::abs(mesh::total_area(c.n.surface.topology, x) / e.area_desired() - 1);
}

// (k_bend = 1 kBT takes Newton 700 iterations at F = 0 on this cell, 30 s: the soft membrane
// wrinkles on the way; bench/stress_study runs it.) The area holds either way: 200 pN pulls the
// membrane with a tension of about F / (pi D) ~ 0.013 pN/nm (D ~ 5 um, the waist), which the
// area constraint (Eq. 3, stiffness K_s = k_surface kBT / L0^2 = 0.44 pN/nm, coarse-graining
// keeps it) answers with dA/A ~ 0.03 at most. Bending changes the shape, not that bound.
TEST(Stress, SoftAndStiffBendingConverge) {
  const double soft = stretched_constraint_error(&core::Parameters::k_bend_kBT, 10);
  const double stiff = stretched_constraint_error(&core::Parameters::k_bend_kBT, 1e4);
  std::printf("[ area error at 200 pN ] k_bend = 10 kBT: %.3g; 1e4 kBT: %.3g\n", soft, stiff);
  EXPECT_LT(soft, 0.03);
  EXPECT_LT(stiff, 0.03);
}

TEST(Stress, SoftAndStiffAreaConstraintConverge) {
  EXPECT_LT(stretched_constraint_error(&core::Parameters::k_surface, 6e4),
            0.1 * stretched_constraint_error(&core::Parameters::k_surface, 6));
}

TEST(Stress, SoftAndStiffVolumeConstraintConverge) {
  EXPECT_LT(stretched_constraint_error(&core::Parameters::k_volume, 6e4),
            0.1 * stretched_constraint_error(&core::Parameters::k_volume, 6));
}

// The sphere deflated to reduced volume 0.6 in one step (the deflation set): Newton converges
// and the shape has the volume asked for, to the constraint's penalty.
TEST(Stress, DeflationToReducedVolume06InOneStep) {
  Cell c = cell("sphere", core::Parameters::deflation());
  const double V = mesh::enclosed_volume(c.n.surface.topology, c.n.surface.x);
  c.p.volume_desired_nm3 = 0.6 * V;
  mesh::Points x = c.n.surface.x;
  const auto r = relax(c, x);
  ASSERT_TRUE(minimizers::converged(r)) << r.message;
  const double A = mesh::total_area(c.n.surface.topology, x);
  const double R = std::sqrt(A / (4 * M_PI));
  EXPECT_NEAR(mesh::enclosed_volume(c.n.surface.topology, x) / (4.0 / 3.0 * M_PI * R * R * R), 0.6,
              0.02);
}
