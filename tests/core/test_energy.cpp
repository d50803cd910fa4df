// The summed energy of Eq. 1: gradients against finite differences for every term and the
// total, rigid-motion invariance, the bending energy of spheres, and the feasible set.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <random>

#include "base/error.hpp"
#include "core/energy.hpp"
#include "core/units.hpp"
#include "mesh/generators.hpp"
#include "tests/core/networks.hpp"

using namespace erythro;
using core::Energy;
using core::Parameters;
using core::Term;
using test_support::mean_link_length;
using test_support::perturbed;

namespace {

// A sphere of the paper's area (R = 3.27 um) whose mean link is near L0 = 75 nm needs ~28,000
// vertices; the tests use coarser networks with L0 set to their mean link length so that the
// WLC works in its physiological range (x = L/Lmax ~ 0.3).

struct Case {
  const char* name;
  mesh::Surface surface;
};

std::vector<Case> catalogue() {
  std::vector<Case> c;
  c.push_back({"icosphere L2", mesh::icosphere(2, 1000.0)});
  c.push_back({"icosphere L3", mesh::icosphere(3, 3270.0)});
  c.push_back({"decimated L4", mesh::decimate(mesh::icosphere(4, 3270.0), 800, 7)});
  c.push_back({"biconcave L3",
               mesh::project_onto(mesh::icosphere(3, 1.0), mesh::Eq14Surface::biconcave())});
  return c;
}

double max_link_length(const mesh::Surface& s) {
  double m = 0;
  for (const auto& l : s.topology.links()) m = std::max(m, (s.x.col(l[0]) - s.x.col(l[1])).norm());
  return m;
}

double min_link_length(const mesh::Surface& s) {
  double m = 1e300;
  for (const auto& l : s.topology.links()) m = std::min(m, (s.x.col(l[0]) - s.x.col(l[1])).norm());
  return m;
}

Parameters for_mesh(const mesh::Surface& s) {
  Parameters p;
  // The projected biconcave network has long links at its rim: keep them well inside Lmax.
  p.L0_nm = std::max(mean_link_length(s), 0.5 * max_link_length(s));
  p.p_nm = 0.1 * p.L0_nm;
  return p;
}

// Max-norm relative error of the analytic gradient against central differences on `count`
// random coordinates (all if count <= 0), step h.
double gradient_error(const Energy& energy, const mesh::Points& x, double h, int count,
                      uint64_t seed) {
  mesh::Points g;
  const auto e = energy.evaluate(x, &g);
  EXPECT_TRUE(e.feasible);
  std::vector<int> idx(x.size());
  std::iota(idx.begin(), idx.end(), 0);
  if (count > 0 && count < static_cast<int>(idx.size())) {
    std::shuffle(idx.begin(), idx.end(), std::mt19937_64(seed));
    idx.resize(count);
  }
  mesh::Points y = x;
  double err = 0, scale = g.cwiseAbs().maxCoeff();
  for (int i : idx) {
    const double keep = y.data()[i];
    y.data()[i] = keep + h;
    const double ep = energy.evaluate(y).total();
    y.data()[i] = keep - h;
    const double em = energy.evaluate(y).total();
    y.data()[i] = keep;
    err = std::max(err, std::abs((ep - em) / (2 * h) - g.data()[i]));
  }
  return err / scale;
}

Parameters only(Parameters p, Term t) {
  p.scale_wlc = t == Term::wlc;
  p.scale_plaquette = t == Term::plaquette;
  p.scale_bending = t == Term::bending;
  p.scale_surface = t == Term::surface;
  p.scale_volume = t == Term::volume;
  return p;
}

std::vector<core::PointLoad> some_loads(int n) {
  return {{0, {20, -5, 3}}, {n / 2, {-20, 1, 0}}, {n - 1, {0, 0, 7.5}}};
}

}  // namespace

TEST(EnergyGradient, EveryTermAndTotalMatchFiniteDifferences) {
  for (auto& c : catalogue()) {
    const Parameters base = for_mesh(c.surface);
    // Perturbed by 10% of the shortest link, so the area and volume differ from the desired
    // values and the hinges are folded both ways, without folding any plaquette over.
    const mesh::Points x = perturbed(c.surface.x, 0.1 * min_link_length(c.surface), 11);
    const int n = c.surface.topology.num_vertices();
    const double h = 1e-4 * min_link_length(c.surface);
    const int count = n > 1000 ? 600 : 0;
    // Prints the measured errors (docs/validation.md quotes them).
    auto check = [&](const Energy& e, const char* what, uint64_t seed) {
      const double err = gradient_error(e, x, h, count, seed);
      std::printf("[ gradient ] %-14s %-22s max relative error %.2e\n", c.name, what, err);
      EXPECT_LT(err, 1e-6) << c.name << ", " << what;
    };
    for (Term t : {Term::wlc, Term::plaquette, Term::bending, Term::surface, Term::volume})
      check(Energy(c.surface.topology, only(base, t), c.surface.x), to_string(t), 1);
    Parameters eq15 = only(base, Term::bending);
    eq15.bending = core::BendingModel::eq15;
    check(Energy(c.surface.topology, eq15, c.surface.x), "bending eq15", 2);
    check(Energy(c.surface.topology, only(base, Term::load), c.surface.x, some_loads(n)),
          "dead loads", 3);
    // The total, with Eq. 15, q = 1.5, per-link reference and loads all at once.
    Parameters all = base;
    all.q = 1.5;
    all.bending = core::BendingModel::eq15;
    all.reference = core::Reference::per_link;
    all.area_desired_nm2 = 1.02 * mesh::total_area(c.surface.topology, c.surface.x);
    check(Energy(c.surface.topology, all, c.surface.x, some_loads(n)), "total, all options", 4);
    check(Energy(c.surface.topology, base, c.surface.x), "total, paper set", 5);
  }
}

TEST(EnergyGradient, DirectionalDerivativeConvergesAtSecondOrder) {
  // Mem3DG-style check: [F(x + s d) - F(x - s d)] / 2s - g.d falls by ~4 as s halves.
  const mesh::Surface s = mesh::decimate(mesh::icosphere(4, 3270.0), 700, 3);
  const Parameters p = for_mesh(s);
  const Energy e(s.topology, p, s.x, some_loads(s.topology.num_vertices()));
  const mesh::Points x = perturbed(s.x, 0.05 * p.L0_nm, 5);
  const mesh::Points d = perturbed(mesh::Points::Zero(3, s.x.cols()), 1.0, 6);
  mesh::Points g;
  e.evaluate(x, &g);
  const double gd = (g.array() * d.array()).sum();
  std::vector<double> err;
  for (double step : {0.4, 0.2, 0.1}) {
    const double fd =
        (e.evaluate(x + step * d).total() - e.evaluate(x - step * d).total()) / (2 * step);
    err.push_back(std::abs(fd - gd));
  }
  EXPECT_NEAR(err[0] / err[1], 4.0, 0.5);
  EXPECT_NEAR(err[1] / err[2], 4.0, 0.5);
}

TEST(EnergyInvariance, EveryTermIsInvariantUnderRigidMotions) {
  const mesh::Surface s =
      mesh::project_onto(mesh::icosphere(3, 1.0), mesh::Eq14Surface::morph(0.6));
  Parameters p = for_mesh(s);
  p.bending = core::BendingModel::eq15;
  const mesh::Points x = perturbed(s.x, 0.1 * p.L0_nm, 9);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  const Eigen::Vector3d shift(1234.5, -321.0, 77.7);
  const mesh::Points moved = (R * x).colwise() + shift;
  for (auto bending : {core::BendingModel::eq4, core::BendingModel::eq15}) {
    p.bending = bending;
    const Energy e(s.topology, p, s.x);
    mesh::Points g0, g1;
    const auto e0 = e.evaluate(x, &g0), e1 = e.evaluate(moved, &g1);
    for (Term t : {Term::wlc, Term::plaquette, Term::bending, Term::surface, Term::volume}) {
      EXPECT_NEAR(e1[t], e0[t], 1e-10 * std::abs(e0[t]) + 1e-9) << to_string(t);
      EXPECT_GT(std::abs(e0[t]), 0) << to_string(t) << " should be non-trivial here";
    }
    // Forces rotate with the body.
    EXPECT_LT((g1 - R * g0).cwiseAbs().maxCoeff(), 1e-8 * g0.cwiseAbs().maxCoeff());
    // Net force and torque of the internal forces vanish.
    EXPECT_LT(g0.rowwise().sum().norm(), 1e-8 * g0.cwiseAbs().maxCoeff() * std::sqrt(x.cols()));
    Eigen::Vector3d torque = Eigen::Vector3d::Zero();
    for (int v = 0; v < x.cols(); ++v)
      torque += Eigen::Vector3d(x.col(v)).cross(Eigen::Vector3d(g0.col(v)));
    EXPECT_LT(torque.norm(), 1e-7 * g0.cwiseAbs().maxCoeff() * x.cwiseAbs().maxCoeff());
  }
}

TEST(EnergyBending, SphereEnergyIsScaleInvariant) {
  Parameters p;
  p.theta0_deg = 0;
  const mesh::Surface a = mesh::icosphere(4, 3270.0), b = mesh::icosphere(4, 6540.0);
  const double ea = Energy(a.topology, only(p, Term::bending), a.x).evaluate(a.x)[Term::bending];
  const double eb = Energy(b.topology, only(p, Term::bending), b.x).evaluate(b.x)[Term::bending];
  EXPECT_NEAR(ea / eb, 1.0, 1e-12);
}

// The convergence of icosphere bending energies to the tessellation's prediction is tested in
// tests/studies/test_sphere_bending.cpp (it uses the studies' table).

TEST(EnergyBending, Eq15EqualsEq4WhenAllPlaquettesAreEqual) {
  const mesh::Surface s = mesh::icosphere(0, 1000.0);  // the icosahedron: 20 equal triangles
  Parameters p = only(Parameters{}, Term::bending);
  const double e4 = Energy(s.topology, p, s.x).evaluate(s.x)[Term::bending];
  p.bending = core::BendingModel::eq15;
  const double e15 = Energy(s.topology, p, s.x).evaluate(s.x)[Term::bending];
  EXPECT_NEAR(e15 / e4, 1.0, 1e-13);
  // ...and differs once the plaquettes differ (the weights are area products).
  const mesh::Surface b =
      mesh::project_onto(mesh::icosphere(2, 1.0), mesh::Eq14Surface::biconcave());
  const double b4 =
      Energy(b.topology, only(Parameters{}, Term::bending), b.x).evaluate(b.x).total();
  const double b15 = Energy(b.topology, p, b.x).evaluate(b.x).total();
  EXPECT_GT(std::abs(b15 / b4 - 1), 1e-3);
}

TEST(EnergyTerms, ConstraintsVanishAtTheirTargetsAndMatchEqs2and3) {
  const mesh::Surface s = mesh::icosphere(3, 3270.0);
  Parameters p = for_mesh(s);
  const Energy own(s.topology, p, s.x);
  const auto e = own.evaluate(s.x);
  EXPECT_LT(e[Term::surface], 1e-15);  // (A - A_d)^2 to rounding
  EXPECT_LT(e[Term::volume], 1e-15);
  p.area_desired_nm2 = 0.9 * own.area_desired();
  p.volume_desired_nm3 = 0.8 * own.volume_desired();
  const auto f = Energy(s.topology, p, s.x).evaluate(s.x);
  const double A = own.area_desired(), V = own.volume_desired(), kBT = core::units::kBT;
  const double L0 = p.L0_nm, Ad = *p.area_desired_nm2, Vd = *p.volume_desired_nm3;
  EXPECT_NEAR(f[Term::surface], 600 * (A - Ad) * (A - Ad) * kBT / (2 * L0 * L0 * Ad),
              1e-9 * f[Term::surface]);
  EXPECT_NEAR(f[Term::volume], 600 * (V - Vd) * (V - Vd) * kBT / (2 * L0 * L0 * L0 * Vd),
              1e-9 * f[Term::volume]);
}

TEST(EnergyTerms, SwitchedOffTermsAreNotBuiltAndScaledTermsScale) {
  const mesh::Surface s = mesh::icosphere(3, 3270.0);
  const Parameters p = for_mesh(s);
  const mesh::Points x = perturbed(s.x, 0.05 * p.L0_nm, 1);
  const auto full = Energy(s.topology, p, s.x).evaluate(x);
  Parameters q = p;
  q.scale_bending = 0;
  q.scale_volume = 0;
  q.scale_wlc = 0.01;
  q.scale_plaquette = 0.01;
  const Energy e(s.topology, q, s.x);
  EXPECT_FALSE(e.active(Term::bending));
  EXPECT_FALSE(e.active(Term::volume));
  EXPECT_FALSE(e.active(Term::load));
  EXPECT_TRUE(e.active(Term::wlc));
  const auto part = e.evaluate(x);
  EXPECT_EQ(part[Term::bending], 0.0);
  EXPECT_EQ(part[Term::volume], 0.0);
  EXPECT_NEAR(part[Term::wlc], 0.01 * full[Term::wlc], 1e-12 * full[Term::wlc]);
  EXPECT_NEAR(part[Term::plaquette], 0.01 * full[Term::plaquette], 1e-12 * full[Term::plaquette]);
  EXPECT_DOUBLE_EQ(part[Term::surface], full[Term::surface]);
}

TEST(EnergyTerms, DeadLoadEnergyIsMinusForceDotPosition) {
  const mesh::Surface s = mesh::icosphere(2, 1000.0);
  const auto loads = some_loads(s.topology.num_vertices());
  const Energy e(s.topology, only(Parameters{}, Term::load), s.x, loads);
  mesh::Points g;
  const double v = e.evaluate(s.x, &g)[Term::load];
  double expect = 0;
  for (const auto& l : loads) expect -= l.force.dot(s.x.col(l.vertex));
  EXPECT_NEAR(v, expect, 1e-9);
  EXPECT_EQ(g.col(0), -loads[0].force);
  EXPECT_EQ(g.col(1), Eigen::Vector3d::Zero());
}

TEST(EnergyReference, PerLinkReferenceIsDilationStressFreeOnAnyNetwork) {
  // Each plaquette's C_q makes the in-plane energy stationary under uniform dilation of the
  // reference geometry, whatever the link lengths; the global L0 does not.
  const mesh::Surface s = mesh::decimate(mesh::icosphere(4, 3270.0), 900, 21);
  Parameters p = for_mesh(s);
  p.scale_bending = p.scale_surface = p.scale_volume = 0;
  auto dilation_stress = [&](const Parameters& q) {
    const Energy e(s.topology, q, s.x);
    const double h = 1e-6;
    return (e.evaluate((1 + h) * s.x).total() - e.evaluate((1 - h) * s.x).total()) /
           (2 * h * e.evaluate(s.x)[Term::wlc]);
  };
  p.reference = core::Reference::per_link;
  EXPECT_LT(std::abs(dilation_stress(p)), 1e-8);
  p.reference = core::Reference::global;
  p.L0_nm *= 0.9;
  EXPECT_GT(std::abs(dilation_stress(p)), 1e-2);
}

TEST(EnergyDomain, BeyondLmaxOrDegenerateIsInfeasible) {
  const mesh::Surface s = mesh::icosphere(2, 1000.0);
  const Parameters p = for_mesh(s);
  const Energy e(s.topology, p, s.x);
  mesh::Points x = s.x;
  EXPECT_TRUE(e.evaluate(x).feasible);
  const int v = s.topology.links()[0][0];
  x.col(v) *= 1.0 + 4 * p.L0_nm * p.lmax_ratio / x.col(v).norm();  // pull far beyond Lmax
  const auto bad = e.evaluate(x);
  EXPECT_FALSE(bad.feasible);
  EXPECT_TRUE(std::isinf(bad.total()));
  x = s.x;
  x(0, 5) = std::nan("");
  EXPECT_FALSE(e.evaluate(x).feasible);
  x = s.x;
  const auto& f = s.topology.triangles()[0];
  x.col(f[2]) = x.col(f[0]);  // collapse a plaquette
  EXPECT_FALSE(e.evaluate(x).feasible);
}

TEST(EnergyDeterminism, ResultsAreBitwiseIndependentOfThreadCount) {
  const mesh::Surface s = mesh::decimate(mesh::icosphere(5, 3270.0), 3000, 2);
  Parameters p = for_mesh(s);
  p.bending = core::BendingModel::eq15;
  const mesh::Points x = perturbed(s.x, 0.05 * p.L0_nm, 4);
  Energy e(s.topology, p, s.x);
  mesh::Points g1, g2;
  e.set_threads(1);
  const double e1 = e.evaluate(x, &g1).total();
  e.set_threads(2);
  const double e2 = e.evaluate(x, &g2).total();
  EXPECT_EQ(e1, e2);
  EXPECT_TRUE((g1.array() == g2.array()).all());
  // And value-only evaluation gives the same value as value-and-gradient.
  EXPECT_EQ(e.evaluate(x).total(), e1);
}

TEST(EnergyErrors, BadInputIsRejectedWithItsName) {
  const mesh::Surface s = mesh::icosphere(1, 1000.0);
  Parameters p;
  p.p_nm = -1;
  try {
    Energy(s.topology, p, s.x);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("parameter p"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Energy(s.topology, Parameters{}, s.x, {{999, {1, 0, 0}}}), Error);
  EXPECT_THROW(Energy(s.topology, Parameters{}, mesh::Points::Zero(3, 5)), Error);
  p = Parameters{};
  p.lmax_ratio = 1.0;
  EXPECT_THROW(Energy(s.topology, p, s.x), Error);
}

TEST(EnergyReference, EquilateralClosedNetworkAtL0IsForceFree) {
  // The icosahedron with links of length L0 is an equilateral closed network: with the
  // stress-free C_q (docs/model.md) its in-plane forces vanish. Every vertex is alike, so the
  // force is radial, and the dilation condition that fixes C_q makes it zero.
  Parameters p = only(Parameters{}, Term::wlc);
  p.scale_plaquette = 1;
  const double circumradius = p.L0_nm * std::sin(2 * M_PI / 5);  // edge = L0
  const mesh::Surface s = mesh::icosphere(0, circumradius);
  const auto& l = s.topology.links()[0];
  ASSERT_NEAR((s.x.col(l[0]) - s.x.col(l[1])).norm(), p.L0_nm, 1e-9);
  const Energy e(s.topology, p, s.x);
  mesh::Points g;
  e.evaluate(s.x, &g);
  // Relative to the tension of one link at L0 (~0.33 pN).
  const double tension =
      core::kernels::Wlc{core::units::kBT / p.p_nm, p.lmax_nm()}.tension(p.L0_nm);
  EXPECT_LT(g.cwiseAbs().maxCoeff(), 1e-10 * tension);
  // A network 5% larger (or the links alone) is not.
  mesh::Points g2;
  e.evaluate(1.05 * s.x, &g2);
  EXPECT_GT(g2.cwiseAbs().maxCoeff(), 1e-2 * tension);
  Energy(s.topology, only(Parameters{}, Term::wlc), s.x).evaluate(s.x, &g2);
  EXPECT_GT(g2.cwiseAbs().maxCoeff(), 0.5 * tension);
}
