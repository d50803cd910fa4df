// The fictitious liquids of the network generator: lattice constant, forces against finite
// differences and against the brute-force reference, constrained dynamics and quench.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mesh/generators.hpp"
#include "mesh/liquid.hpp"

namespace erythro::mesh {
namespace {

// n points spread at random on a sphere patch of radius R (nm) about +z, at least `gap` nm
// apart (so no pair sits in the steep core of the potentials).
Points random_patch(int n, double R, double half_angle, double gap, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Points x(3, n);
  int k = 0;
  while (k < n) {
    const Eigen::Vector3d d =
        Eigen::Vector3d(u(rng) * half_angle, u(rng) * half_angle, 1).normalized();
    const Eigen::Vector3d p = R * d;
    bool ok = true;
    for (int j = 0; j < k; ++j) ok = ok && (x.col(j) - p).norm() > gap;
    if (ok) x.col(k++) = p;
  }
  return x;
}

TEST(Liquid, TriangularLatticeConstantOfLennardJones) {
  // Without cutoff, the lattice sums give a0 = (2 S12 / S6)^(1/6) sigma = 1.11145 sigma (the
  // paper's value); a long cutoff converges to it.
  EXPECT_NEAR(lj_triangular_lattice_constant(40.0), 1.11145, 2e-5);
  // The generator's cutoff of 2.5 sigma shifts it; sigma is chosen from the shifted value so the
  // lattice constant is exactly L0.
  const double a25 = lj_triangular_lattice_constant(2.5);
  EXPECT_GT(std::abs(a25 - 1.11145), 1e-4);
  const LiquidPotential p = LiquidPotential::lennard_jones(75.0);
  EXPECT_NEAR(p.sigma_nm * a25, 75.0, 1e-9);
  // The cut potential is slightly softer at long range: within a few percent of the uncut value.
  EXPECT_GT(a25, 1.05);
  EXPECT_LT(a25, 1.15);
}

class LiquidForces : public ::testing::TestWithParam<LiquidKind> {};

TEST_P(LiquidForces, ReferenceForcesMatchFiniteDifferences) {
  LiquidPotential p = LiquidPotential::lennard_jones(75.0);
  p.kind = GetParam();
  p.sw_theta0_deg = 100;  // off the default, so the angular term has a generic minimum
  const Points x = random_patch(40, 1000, 0.35, 0.9 * p.sigma_nm, 7);
  Points f;
  const double e = liquid_energy_reference(p, x, &f);
  EXPECT_TRUE(std::isfinite(e));
  double worst = 0, scale = f.cwiseAbs().maxCoeff();
  const double h = 1e-5;
  for (int i = 0; i < x.cols(); ++i)
    for (int k = 0; k < 3; ++k) {
      Points xp = x, xm = x;
      xp(k, i) += h;
      xm(k, i) -= h;
      const double fd =
          -(liquid_energy_reference(p, xp, nullptr) - liquid_energy_reference(p, xm, nullptr)) /
          (2 * h);
      worst = std::max(worst, std::abs(fd - f(k, i)));
    }
  EXPECT_LT(worst / scale, 1e-6) << "largest force " << scale;
}

TEST_P(LiquidForces, NeighbourListForcesMatchTheReference) {
  LiquidPotential p = LiquidPotential::lennard_jones(75.0);
  p.kind = GetParam();
  const double R = 1000;
  const Points x = random_patch(60, R, 0.4, 0.9 * p.sigma_nm, 11);
  Points f;
  const double e = liquid_energy_reference(p, x, &f);
  Eq14Surface sphere{R, 1, 0, 0};
  const Eq14ParticleSurface surface(sphere);
  Liquid liquid(x, p, 1);
  liquid.place_on(surface, 0.0);
  EXPECT_NEAR(liquid.energy(), e, 1e-9 * std::abs(e));
  // The liquid reports tangential forces: compare with the reference's tangential part.
  double worst = 0;
  for (int i = 0; i < x.cols(); ++i) {
    const Eigen::Vector3d n = liquid.positions().col(i).normalized();
    const Eigen::Vector3d ft = f.col(i) - f.col(i).dot(n) * n;
    worst = std::max(worst, (ft - liquid.forces().col(i)).norm());
  }
  EXPECT_LT(worst, 1e-9 * f.cwiseAbs().maxCoeff());
}

INSTANTIATE_TEST_SUITE_P(Kinds, LiquidForces,
                         ::testing::Values(LiquidKind::lennard_jones, LiquidKind::stillinger_weber),
                         [](const auto& info) { return to_string(info.param); });

TEST(Liquid, Eq14ProjectionLandsOnTheSurfaceWithTheOutwardNormal) {
  const Eq14ParticleSurface surface(Eq14Surface::biconcave());
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d start = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    Eigen::Vector3d p = surface.shape().project_radially(start) + 30.0 * start;
    const Eigen::Vector3d n = surface.project(p);
    EXPECT_LT(surface.shape().distance(p), 1e-6);
    EXPECT_NEAR(n.norm(), 1, 1e-12);
    // Outward: a small step along n leaves the enclosed region (|y| above the half-thickness).
    const Eigen::Vector3d q = p + 1.0 * n;
    const double r = std::hypot(q.x(), q.z());
    EXPECT_TRUE(r > surface.shape().R || std::abs(q.y()) > surface.shape().half_thickness(r));
  }
}

TEST(Liquid, LangevinDynamicsStaysOnTheSurfaceAtTheTargetTemperature) {
  // 500 LJ particles at lattice density on a sphere: the thermostat holds kT on average, and
  // every particle stays on the sphere.
  const int n = 500;
  const LiquidPotential p = LiquidPotential::lennard_jones(75.0);
  const double area_per = std::sqrt(3.0) / 2 * 75.0 * 75.0;
  const double R = std::sqrt(n * area_per / (4 * 3.14159265358979));
  Surface ico = icosphere(3, R);  // 642 vertices
  ico = decimate(ico, 642 - n, 5);
  const Eq14ParticleSurface surface(Eq14Surface{R, 1, 0, 0});
  Liquid liquid(ico.x, p, 9);
  const double kT = 0.4;
  liquid.place_on(surface, kT);
  LangevinSettings s;
  s.kT = kT;
  double sum = 0;
  int count = 0;
  for (int it = 0; it < 3000; ++it) {
    liquid.step(surface, s);
    if (it >= 1000) sum += liquid.temperature(), ++count;
  }
  EXPECT_NEAR(sum / count, kT, 0.03 * kT);
  const Eigen::ArrayXd r = liquid.positions().colwise().norm().transpose().array();
  EXPECT_LT((r - R).abs().maxCoeff(), 1e-6);
}

TEST(Liquid, QuenchReachesAnInherentStructure) {
  const LiquidPotential p = LiquidPotential::lennard_jones(75.0);
  Surface ico = icosphere(3, 900);
  ico = decimate(ico, 100, 2);
  const Eq14ParticleSurface surface(Eq14Surface{900, 1, 0, 0});
  Liquid liquid(ico.x, p, 4);
  liquid.place_on(surface, 0.5);
  LangevinSettings s;
  s.kT = 0.5;
  for (int it = 0; it < 200; ++it) liquid.step(surface, s);
  const double before = liquid.energy();
  QuenchSettings tight;
  tight.force_tolerance = 1e-6;
  const QuenchReport q = liquid.quench(surface, tight);
  EXPECT_TRUE(q.converged) << q.steps << " steps, max force " << q.max_force;
  EXPECT_LT(q.max_force, 1e-6);
  EXPECT_LT(q.energy, before);
}

}  // namespace
}  // namespace erythro::mesh

#include <omp.h>

namespace erythro::mesh {
namespace {

TEST(Liquid, TrajectoryDoesNotDependOnTheNumberOfThreads) {
  // The forces are summed in a fixed chunk order, so a seeded run is reproducible bit for bit
  // on one thread or many.
  // 7,000 particles: above the size from which the force loop runs in parallel.
  const double R = 3270 * std::sqrt(7000 / 28673.0);
  Surface ico = icosphere(5, R);
  ico = decimate(ico, 10242 - 7000, 3);
  const Eq14ParticleSurface surface(Eq14Surface{R, 1, 0, 0});
  auto run = [&](int threads) {
    const int before = omp_get_max_threads();
    omp_set_num_threads(threads);
    Liquid liquid(ico.x, LiquidPotential::lennard_jones(75.0), 12);
    liquid.place_on(surface, 1.0);
    LangevinSettings s;
    s.kT = 1.0;
    for (int it = 0; it < 100; ++it) liquid.step(surface, s);
    omp_set_num_threads(before);
    return Points(liquid.positions());
  };
  const Points one = run(1), two = run(2);
  EXPECT_EQ((one - two).cwiseAbs().maxCoeff(), 0.0);
}

}  // namespace
}  // namespace erythro::mesh
