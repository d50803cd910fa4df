// The CGMD integrator (minimizers/cgmd.hpp) and FIRE (minimizers/fire.hpp): the Gear
// predictor-corrector's order of accuracy, energy conservation without a thermostat, the
// Berendsen thermostat's temperature and equipartition, the zero-temperature runs reaching the
// Newton minimum, bit-for-bit restarts, and clear failures.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "base/error.hpp"
#include "core/energy.hpp"
#include "minimizers/cgmd.hpp"
#include "minimizers/fire.hpp"
#include "minimizers/newton.hpp"
#include "tests/core/networks.hpp"
#include "tests/temp_path.hpp"

using namespace erythro;
using namespace erythro::minimizers;

namespace {

// F = sum_i k_i x_i^2 / 2: independent harmonic oscillators, one per coordinate.
class Harmonic : public Problem {
 public:
  explicit Harmonic(Eigen::VectorXd k) : k_(std::move(k)) {}
  int dimension() const override { return static_cast<int>(k_.size()); }
  double value(const Eigen::VectorXd& x, Eigen::VectorXd* g) const override {
    if (g) *g = k_.cwiseProduct(x);
    return 0.5 * x.dot(k_.cwiseProduct(x));
  }
  bool hessian(const Eigen::VectorXd&, core::Hessian& H, core::HessianKind) const override {
    const int n = dimension();
    H.sparse.resize(n, n);
    std::vector<Eigen::Triplet<double>> t;
    for (int i = 0; i < n; ++i) t.emplace_back(i, i, k_[i]);
    H.sparse.setFromTriplets(t.begin(), t.end());
    H.U.resize(n, 0);
    H.C.resize(0, 0);
    return true;
  }

 private:
  Eigen::VectorXd k_;
};

const double kMass = 1e7 * kPnNs2PerNmPerDalton;

// x(t) = cos(omega t) on every coordinate (omega = 1/ns), integrated from the exact scaled
// derivatives to t = 10 ns without a thermostat; the largest error in x and in v.
double harmonic_error(double dt) {
  const Harmonic h(Eigen::VectorXd::Constant(6, kMass));  // omega^2 = k / m = 1 / ns^2
  GearState s;
  s.dt_ns = dt;
  s.r = Eigen::MatrixXd::Zero(6, 6);
  const double derivative[6] = {1, 0, -1, 0, 1, 0};  // d^k cos / dt^k at 0
  double scale = 1;
  for (int k = 0; k < 6; ++k) {
    s.r.col(k).setConstant(scale * derivative[k]);
    scale *= dt / (k + 1);
  }
  CgmdSettings settings;
  settings.thermostat_steps = 0;
  Cgmd md(h, s, settings);
  const int steps = static_cast<int>(std::lround(10.0 / dt));
  for (int i = 0; i < steps; ++i) EXPECT_TRUE(md.step()) << md.failure();
  const double t = md.time_ns();
  return std::max((md.positions().array() - std::cos(t)).abs().maxCoeff(),
                  (md.velocities().array() + std::sin(t)).abs().maxCoeff());
}

// The small network relaxed by Newton: the minimum the thermal runs fluctuate about.
struct Relaxed {
  test_support::SmallNetwork n;
  std::unique_ptr<core::Energy> energy;
  std::unique_ptr<EnergyProblem> problem;
  Eigen::VectorXd x;
  double energy_min = 0;
};
Relaxed relaxed(uint64_t seed) {
  Relaxed r;
  r.n = test_support::small_network(seed);
  r.energy = std::make_unique<core::Energy>(r.n.s.topology, r.n.p, r.n.s.x);
  r.problem = std::make_unique<EnergyProblem>(*r.energy);
  r.x = flat(r.n.s.x);
  Newton newton;
  newton.options().tolerances.residual_rms_pN = 1e-9;
  const Report rep = newton.minimize(*r.problem, r.x);
  EXPECT_TRUE(stationary(rep.stop)) << rep.message;
  r.energy_min = rep.energy;
  return r;
}

}  // namespace

TEST(Gear, IsFifthOrderOnAHarmonicOscillator) {
  const double e1 = harmonic_error(0.04), e2 = harmonic_error(0.02), e3 = harmonic_error(0.01);
  const double order12 = std::log2(e1 / e2), order23 = std::log2(e2 / e3);
  std::printf(
      "Gear on x'' = -x to t = 10: error %.3g, %.3g, %.3g at omega dt = 0.04, 0.02, "
      "0.01; order %.2f, %.2f\n",
      e1, e2, e3, order12, order23);
  // Halving dt divides the error by 2^5 = 32: wrong corrector coefficients (e.g. 3/20, those
  // for velocity-dependent forces) or a wrong predictor make it fall more slowly.
  EXPECT_NEAR(order23, 5.0, 0.3) << e1 << " " << e2 << " " << e3;
  EXPECT_NEAR(order12, 5.0, 0.4);
  EXPECT_LT(e3, 1e-9);
}

TEST(Gear, IsStableBelowTheDocumentedLimitAndBlowsUpAboveIt) {
  // omega dt = 0.3 stays bounded for 5,000 steps (beyond about 0.32 the oscillation grows
  // slowly); 0.7 grows fast and the run stops with the reason.
  const Harmonic h(Eigen::VectorXd::Constant(6, kMass));
  const Eigen::VectorXd x = Eigen::VectorXd::Constant(6, 1.0);
  for (double omega_dt : {0.1, 0.3, 0.7}) {
    CgmdSettings s;
    s.thermostat_steps = 0;
    s.dt_ns = omega_dt;
    s.initial_temperature_K = 0;
    Cgmd md(h, x, s);
    int steps = 0;
    while (steps < 5000 && md.step()) ++steps;
    if (omega_dt < 0.32) {
      EXPECT_EQ(steps, 5000) << md.failure();
      // Energy kept to 1e-2 at the stability edge, 1e-4 at the rule's 0.1.
      const double e = md.predicted_potential_energy() + md.kinetic_energy(), e0 = 3 * kMass;
      EXPECT_NEAR(e / e0, 1.0, omega_dt < 0.2 ? 1e-4 : 1e-2);
    } else {
      EXPECT_LT(steps, 5000);
      EXPECT_NE(md.failure().find("blew up"), std::string::npos) << md.failure();
      EXPECT_TRUE(md.positions().allFinite());
    }
  }
}

TEST(Gear, TimeStepRuleUsesTheStiffestMode) {
  Eigen::VectorXd k(9);
  k << 1, 2, 3, 4, 5, 6, 7, 800, 9;
  const Harmonic h(k);
  EXPECT_NEAR(largest_hessian_eigenvalue(h, Eigen::VectorXd::Zero(9)), 800, 800 * 1e-6);
  CgmdSettings s;
  EXPECT_NEAR(cgmd_time_step(h, Eigen::VectorXd::Zero(9), s), 0.1 / std::sqrt(800 / kMass), 1e-6);
  s.omega_dt = 0.6;
  EXPECT_THROW(cgmd_time_step(h, Eigen::VectorXd::Zero(9), s), Error);
}

TEST(Cgmd, ConservesEnergyWithoutThermostatOnASmallMembrane) {
  const Relaxed r = relaxed(1);
  CgmdSettings s;
  s.thermostat_steps = 0;
  s.initial_temperature_K = 300;
  Cgmd md(*r.problem, r.x, s);
  const double h0 = md.potential_energy() + md.kinetic_energy();
  const double kT_dof = 0.5 * md.degrees_of_freedom() * kBoltzmannPnNmPerK * 300;
  double drift = 0;
  for (int i = 1; i <= 20000; ++i) {
    ASSERT_TRUE(md.step()) << md.failure();
    if (i % 200 == 0)
      drift = std::max(drift, std::abs(md.potential_energy() + md.kinetic_energy() - h0));
  }
  std::printf(
      "NVE, 150 junctions, 20,000 steps: largest |H - H0| = %.3g pN nm = %.3g of "
      "(n_dof/2) kB T; T at the end %.1f K\n",
      drift, drift / kT_dof, md.temperature_K());
  // The total energy stays within 1e-3 of the thermal energy the run started with.
  EXPECT_LT(drift / kT_dof, 1e-3) << "drift " << drift << " pN nm";
  // The fluctuations share the energy: about half is potential after 20,000 steps.
  EXPECT_GT(md.temperature_K(), 60);
  EXPECT_LT(md.temperature_K(), 250);
}

TEST(Cgmd, ThermostatHoldsTheTemperatureAndEquipartition) {
  const Relaxed r = relaxed(2);
  CgmdSettings s;  // the paper's: 300 K, tau = 300 steps, 1e7 Da
  Cgmd md(*r.problem, r.x, s);
  for (int i = 0; i < 3000; ++i) ASSERT_TRUE(md.step()) << md.failure();
  // Time averages over 30,000 steps: the kinetic temperature, the kinetic energy per Cartesian
  // direction, and the configurational temperature <|dF/dx|^2> / <tr H> / kB (which holds for
  // the Boltzmann distribution of the same energy, so it tests that the potential degrees of
  // freedom are thermal too).
  double T = 0, gg = 0, trace = 0;
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  int samples = 0;
  core::Hessian H;
  Eigen::VectorXd g;
  for (int i = 1; i <= 30000; ++i) {
    ASSERT_TRUE(md.step()) << md.failure();
    T += md.temperature_K();
    const Eigen::VectorXd v = md.velocities();
    axis += 0.5 * md.mass() * v.reshaped(3, v.size() / 3).rowwise().squaredNorm();
    if (i % 50 == 0) {
      const Eigen::VectorXd x = md.positions();
      r.problem->value(x, &g);
      ASSERT_TRUE(r.problem->hessian(x, H, core::HessianKind::exact));
      gg += g.squaredNorm();
      trace += H.sparse.diagonal().sum() + (H.U * H.C).cwiseProduct(H.U).sum();
      ++samples;
    }
  }
  T /= 30000;
  axis /= 30000;
  std::printf(
      "Berendsen 300 K, 150 junctions, 30,000 steps: <T> = %.2f K; kinetic energy per "
      "axis / (n_dof/6) kB T = %.4f, %.4f, %.4f; configurational T = %.1f K\n",
      T, axis[0] / (0.5 * (md.degrees_of_freedom() / 3.0) * kBoltzmannPnNmPerK * 300),
      axis[1] / (0.5 * (md.degrees_of_freedom() / 3.0) * kBoltzmannPnNmPerK * 300),
      axis[2] / (0.5 * (md.degrees_of_freedom() / 3.0) * kBoltzmannPnNmPerK * 300),
      gg / trace / kBoltzmannPnNmPerK);
  EXPECT_NEAR(T, 300, 0.02 * 300);
  const double per_axis = 0.5 * (md.degrees_of_freedom() / 3.0) * kBoltzmannPnNmPerK * 300;
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(axis[a] / per_axis, 1.0, 0.05) << "axis " << a;
  const double T_conf = gg / trace / kBoltzmannPnNmPerK;
  EXPECT_NEAR(T_conf, 300, 0.05 * 300) << samples << " samples";
}

TEST(Cgmd, DampedRunAndFireReachTheNewtonMinimum) {
  const Relaxed r = relaxed(3);
  const Eigen::VectorXd start = flat(test_support::perturbed(r.n.s.x, 0.05 * r.n.p.L0_nm, 3));
  // Zero temperature: Berendsen rescaling by sqrt(1 - 1/300) per step damps the motion
  // (damped_cgmd, the minimizer behind --solver cgmd).
  Eigen::VectorXd xd = start;
  DampedCgmdOptions d;
  d.tolerances.residual_rms_pN = 1e-6;
  d.tolerances.max_iterations = 400000;
  const Report damped = damped_cgmd(*r.problem, xd, d);
  EXPECT_EQ(damped.stop, StopReason::residual) << damped.message;
  const int steps = damped.iterations;
  std::printf("damped (T0 = 0) run: %d steps to 1e-6 pN RMS, energy %+.3g pN nm from Newton's\n",
              steps, damped.energy - r.energy_min);
  EXPECT_NEAR(damped.energy, r.energy_min, 1e-9 * std::abs(r.energy_min));
  // It is the CGMD integrator at T0 = 0 from rest: the same trajectory step for step.
  CgmdSettings s;
  s.temperature_K = 0;
  Cgmd md(*r.problem, start, s);
  for (int i = 0; i < steps; ++i) ASSERT_TRUE(md.step()) << md.failure();
  EXPECT_EQ(md.positions(), xd);

  Eigen::VectorXd x = start;
  FireOptions o;
  o.tolerances.residual_rms_pN = 1e-6;
  o.tolerances.max_iterations = 200000;
  const Report rep = fire(*r.problem, x, o);
  EXPECT_EQ(rep.stop, StopReason::residual) << rep.message;
  std::printf("FIRE: %d steps to 1e-6 pN RMS, energy %+.3g pN nm from Newton's\n", rep.iterations,
              rep.energy - r.energy_min);
  EXPECT_NEAR(rep.energy, r.energy_min, 1e-9 * std::abs(r.energy_min));
  // FIRE needs far fewer steps than the damped run.
  EXPECT_LT(rep.iterations, steps / 4) << rep.iterations << " FIRE steps, " << steps << " damped";
}

TEST(Cgmd, RestartContinuesTheSameTrajectoryBitForBit) {
  const Relaxed r = relaxed(4);
  CgmdSettings s;
  s.seed = 7;
  Cgmd straight(*r.problem, r.x, s);
  for (int i = 0; i < 400; ++i) ASSERT_TRUE(straight.step());

  Cgmd first(*r.problem, r.x, s);
  for (int i = 0; i < 150; ++i) ASSERT_TRUE(first.step());
  const std::string path = test_support::temp_path("cgmd.checkpoint");
  write_checkpoint(path, first.state(), "{\"note\": 1}");
  std::string text;
  Cgmd resumed(*r.problem, read_checkpoint(path, r.problem->dimension(), &text), s);
  EXPECT_EQ(text, "{\"note\": 1}");
  for (int i = 0; i < 250; ++i) ASSERT_TRUE(resumed.step());
  EXPECT_EQ(resumed.steps(), 400);
  // Exactly equal: every bit of every scaled derivative.
  EXPECT_TRUE((resumed.state().r.array() == straight.state().r.array()).all());
  // The seed decides the velocities; another gives another trajectory.
  s.seed = 8;
  Cgmd other(*r.problem, r.x, s);
  EXPECT_GT((other.velocities() - Cgmd(*r.problem, r.x, CgmdSettings{}).velocities()).norm(), 0);

  // A checkpoint cut short, or of another network, is refused by name.
  {
    std::ifstream in(path, std::ios::binary);
    std::string all((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(path, std::ios::binary) << all.substr(0, all.size() / 2);
  }
  try {
    read_checkpoint(path, r.problem->dimension(), nullptr);
    ADD_FAILURE() << "a truncated checkpoint was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos);
  }
  write_checkpoint(path, first.state(), "");
  EXPECT_THROW(read_checkpoint(path, r.problem->dimension() + 3, nullptr), Error);
  std::filesystem::remove(path);
}

TEST(Cgmd, StopsWithTheReasonWhenALinkReachesLmax) {
  const Relaxed r = relaxed(5);
  // A huge tweezers load pulls the end links to Lmax: the run stops naming the link, with the
  // state before the failing step left finite and in the domain.
  const core::Energy pulled(r.n.s.topology, r.n.p, r.n.s.x,
                            core::tweezers_loads(r.n.s.x, 1e5, 0.05));
  const EnergyProblem problem(pulled);
  CgmdSettings s;
  s.initial_temperature_K = 0;
  Cgmd md(problem, r.x, s);
  int steps = 0;
  while (steps < 100000 && md.step()) ++steps;
  ASSERT_LT(steps, 100000);
  EXPECT_NE(md.failure().find("left the energy's domain"), std::string::npos) << md.failure();
  EXPECT_NE(md.failure().find("Lmax"), std::string::npos) << md.failure();
  EXPECT_TRUE(std::isfinite(problem.value(md.positions(), nullptr)));
}
