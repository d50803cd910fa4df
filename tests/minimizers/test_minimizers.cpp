// The minimizers on the energy of Eq. 1: the feasible step, Newton and L-BFGS reaching the same
// equilibrium from the same start, and how runs end.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <random>

#include "core/energy.hpp"
#include "mesh/generators.hpp"
#include "minimizers/certify.hpp"
#include "minimizers/lbfgs.hpp"
#include "minimizers/newton.hpp"
#include "tests/core/networks.hpp"

using namespace erythro;
using minimizers::EnergyProblem;
using minimizers::StopReason;

namespace {

struct Scene {
  mesh::Surface s;
  core::Parameters p;
  mesh::Points start;
};

Scene small_scene(uint64_t seed) {
  Scene sc;
  sc.s = mesh::decimate(mesh::icosphere(3, 1000.0), 150, seed);
  sc.p = core::Parameters::tweezers().coarse_grained(test_support::mean_link_length(sc.s));
  sc.start = test_support::perturbed(sc.s.x, 0.05 * sc.p.L0_nm, seed);
  return sc;
}

// Largest vertex distance between two shapes after the best rigid alignment (Kabsch): a free
// cell may end up turned by rounding-level torques.
double aligned_distance(const mesh::Points& a, const mesh::Points& b) {
  const Eigen::Vector3d ca = a.rowwise().mean(), cb = b.rowwise().mean();
  const mesh::Points A = a.colwise() - ca, B = b.colwise() - cb;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(B * A.transpose(),
                                        Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixV() * svd.matrixU().transpose();
  if (R.determinant() < 0) {
    Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
    D(2, 2) = -1;
    R = svd.matrixV() * D * svd.matrixU().transpose();
  }
  return ((R * B) - A).colwise().norm().maxCoeff();
}

}  // namespace

TEST(MaxStep, StopsAtLmaxAndBeforeAFoldedPlaquette) {
  const Scene sc = small_scene(1);
  const core::Energy e(sc.s.topology, sc.p, sc.s.x);
  const EnergyProblem problem(e);
  const Eigen::VectorXd x = minimizers::flat(sc.s.x);
  // Pull vertex 0 outward: its links reach Lmax at the returned step.
  Eigen::VectorXd d = Eigen::VectorXd::Zero(x.size());
  d.segment<3>(0) = sc.s.x.col(0).normalized();
  const double t = problem.max_step(x, d);
  ASSERT_TRUE(std::isfinite(t));
  const Eigen::VectorXd xt = x + t * d;
  double longest = 0;
  for (int i = 0; i < sc.s.topology.num_links(); ++i) {
    const auto& l = sc.s.topology.links()[i];
    longest = std::max(longest,
                       (xt.segment<3>(3 * l[0]) - xt.segment<3>(3 * l[1])).norm() / e.link_lmax(i));
  }
  EXPECT_NEAR(longest, 1.0, 1e-9);
  EXPECT_TRUE(std::isfinite(problem.value(x + 0.999 * t * d, nullptr)));
  EXPECT_FALSE(std::isfinite(problem.value(x + 1.001 * t * d, nullptr)));
  // Push vertex 0 inward through the cell: a plaquette would turn over first.
  core::Parameters no_wlc = sc.p;
  no_wlc.scale_wlc = 0;
  const core::Energy e2(sc.s.topology, no_wlc, sc.s.x);
  const double t2 = EnergyProblem(e2).max_step(x, -d);
  ASSERT_TRUE(std::isfinite(t2));
  // At t2 one plaquette stands on edge (N(t) . N(0) = 0); before it, none has turned.
  auto least_alignment = [&](double t) {
    const Eigen::VectorXd y = x - t * d;
    double least = 1e300;
    for (const auto& f : sc.s.topology.triangles()) {
      auto N = [&](const Eigen::VectorXd& z) {
        const Eigen::Vector3d a = z.segment<3>(3 * f[0]), b = z.segment<3>(3 * f[1]),
                              c = z.segment<3>(3 * f[2]);
        return Eigen::Vector3d((b - a).cross(c - a));
      };
      least = std::min(least, N(y).dot(N(x)) / N(x).squaredNorm());
    }
    return least;
  };
  EXPECT_NEAR(least_alignment(t2), 0.0, 1e-9);
  EXPECT_GT(least_alignment(0.99 * t2), 0.0);
}

TEST(Minimizers, NewtonAndLbfgsReachTheSameEquilibrium) {
  for (const bool loaded : {false, true}) {
    const Scene sc = small_scene(2);
    std::vector<core::PointLoad> loads;
    if (loaded) loads = core::tweezers_loads(sc.s.x, 30.0);
    const core::Energy e(sc.s.topology, sc.p, sc.s.x, loads);
    const EnergyProblem problem(e);
    minimizers::Tolerances tol;
    tol.residual_rms_pN = 1e-8;
    Eigen::VectorXd xn = minimizers::flat(sc.start), xl = xn;
    minimizers::NewtonOptions no;
    no.tolerances = tol;
    minimizers::Newton newton(no);
    const minimizers::Report rn = newton.minimize(problem, xn);
    minimizers::LbfgsOptions lo;
    lo.tolerances = tol;
    lo.tolerances.residual_rms_pN = 1e-6;  // L-BFGS's line search meets rounding earlier
    lo.tolerances.max_iterations = 100000;
    const minimizers::Report rl = minimizers::lbfgs(problem, xl, lo);
    ASSERT_EQ(rn.stop, StopReason::residual) << rn.message;
    ASSERT_EQ(rl.stop, StopReason::residual) << rl.message;
    EXPECT_LE(rn.residual_rms_pN, 1e-8);
    std::printf("loaded %d: newton %d iterations, lbfgs %d evaluations, energies differ by %.2e\n",
                loaded, rn.iterations, rl.evaluations, rl.energy / rn.energy - 1);
    EXPECT_LT(rn.iterations, 30);
    EXPECT_NEAR(rl.energy / rn.energy, 1.0, 1e-9) << "loaded " << loaded;
    EXPECT_LT(aligned_distance(minimizers::points(xn), minimizers::points(xl)), 1e-2)
        << "loaded " << loaded;
    // The relaxed shape is a minimum: lower than the start.
    EXPECT_LT(rn.energy, problem.value(minimizers::flat(sc.start), nullptr));
  }
}

TEST(Minimizers, ReuseTheFactorizationAcrossLoadSteps) {
  const Scene sc = small_scene(3);
  minimizers::Newton newton;
  newton.options().tolerances.residual_rms_pN = 1e-7;
  Eigen::VectorXd x = minimizers::flat(sc.s.x);
  int total_factorizations = 0, total_iterations = 0;
  for (double F : {0.0, 10.0, 20.0}) {
    const core::Energy e(sc.s.topology, sc.p, sc.s.x, core::tweezers_loads(sc.s.x, F));
    const minimizers::Report r = newton.minimize(EnergyProblem(e), x);
    ASSERT_EQ(r.stop, StopReason::residual) << r.message;
    total_factorizations += r.factorizations;
    total_iterations += r.iterations;
  }
  // Warm starts and a kept factor (PCG preconditioner): fewer factorizations than Newton steps.
  EXPECT_LT(total_factorizations, total_iterations);
}

TEST(Minimizers, EveryRunSaysHowItEnded) {
  const Scene sc = small_scene(4);
  const core::Energy e(sc.s.topology, sc.p, sc.s.x);
  const EnergyProblem problem(e);
  Eigen::VectorXd x = minimizers::flat(sc.start);
  minimizers::Newton newton;
  newton.options().tolerances.max_iterations = 1;
  minimizers::Report r = newton.minimize(problem, x);
  EXPECT_EQ(r.stop, StopReason::max_iterations);
  EXPECT_FALSE(r.message.empty());
  EXPECT_GT(r.residual_rms_pN, 0);
  // A start outside the domain is refused by both solvers.
  mesh::Points bad = sc.s.x;
  bad.col(0) *= 10;
  Eigen::VectorXd xb = minimizers::flat(bad);
  EXPECT_EQ(newton.minimize(problem, xb).stop, StopReason::infeasible_start);
  EXPECT_EQ(minimizers::lbfgs(problem, xb).stop, StopReason::infeasible_start);
  // L-BFGS with an evaluation budget.
  minimizers::LbfgsOptions lo;
  lo.tolerances.max_iterations = 20;
  Eigen::VectorXd xl = minimizers::flat(sc.start);
  r = minimizers::lbfgs(problem, xl, lo);
  EXPECT_EQ(r.stop, StopReason::max_iterations);
  EXPECT_LE(r.evaluations, 22);
}

namespace {
// f(x) = -sum x on the domain x < 1 (each coordinate): the minimum is on the boundary, which
// every descent direction runs into. A start 1e-15 from it leaves Newton steps of rounding size.
class Wall : public minimizers::Problem {
 public:
  int dimension() const override { return 6; }
  double value(const Eigen::VectorXd& x, Eigen::VectorXd* g) const override {
    if ((x.array() >= 1).any()) return std::numeric_limits<double>::infinity();
    if (g) *g = -Eigen::VectorXd::Ones(6);
    return -x.sum();
  }
  bool hessian(const Eigen::VectorXd&, core::Hessian& H, core::HessianKind) const override {
    H.sparse.resize(6, 6);
    H.sparse.setIdentity();
    H.sparse *= 1e-20;  // flat: the Newton step is as long as the domain lets it be
    H.U.resize(6, 0);
    H.C.resize(0, 0);
    return true;
  }
  double max_step(const Eigen::VectorXd& x, const Eigen::VectorXd& d) const override {
    double t = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 6; ++i)
      if (d[i] > 0) t = std::min(t, (1 - x[i]) / d[i]);
    return t;
  }
};
}  // namespace

// Steps blocked by the domain's boundary move the vertices by rounding only: Newton says so
// after a few, instead of spinning until the iteration or time limit.
TEST(Minimizers, NewtonStopsWhenTheDomainBlocksEveryStep) {
  const Wall problem;
  Eigen::VectorXd x = Eigen::VectorXd::Constant(6, 1 - 1e-15);
  minimizers::Newton newton;
  newton.options().tolerances.max_iterations = 1000;
  const minimizers::Report r = newton.minimize(problem, x);
  EXPECT_EQ(r.stop, StopReason::line_search) << r.message;
  EXPECT_LE(r.iterations, 10);
  EXPECT_NE(r.message.find("no progress"), std::string::npos) << r.message;
  EXPECT_TRUE(x.allFinite());
  EXPECT_TRUE((x.array() < 1).all());
}

// Newton's convex fallback (docs/model.md, "Newton's method"): far from a minimum of a strongly
// compressed network (its reference REF times the start), the exact Hessian is so indefinite
// that no shift up to 1e-2 of its mean diagonal (trust region) or 1e-3 (Levenberg-Marquardt)
// makes it positive definite, and Newton steps on the convex approximation's factor (the trust
// region uses it as CG's preconditioner, the exact Hessian staying CG's operator;
// Levenberg-Marquardt steps on it). Both still end at the same state, to 1e-9 of the energy,
// which the certificate verifies as a minimum (minimizers/certify.hpp).
TEST(Minimizers, NewtonFallsBackToTheConvexHessianAndStillReachesTheMinimum) {
  const Scene sc = small_scene(4);
  const core::Energy e(sc.s.topology, sc.p, 1.3 * sc.s.x);
  const EnergyProblem problem(e);
  std::vector<double> energies;
  for (const auto glob :
       {minimizers::Globalization::trust_region, minimizers::Globalization::levenberg_marquardt}) {
    minimizers::NewtonOptions o;
    o.globalization = glob;
    o.tolerances.residual_rms_pN = 1e-8;
    minimizers::Newton newton(o);
    Eigen::VectorXd x = minimizers::flat(sc.start);
    const minimizers::Report r = newton.minimize(problem, x);
    std::printf("%s: %d iterations, %d convex, %d factorizations, E %.10e\n",
                glob == minimizers::Globalization::trust_region ? "trust region" : "LM",
                r.iterations, r.convex_steps, r.factorizations, r.energy);
    EXPECT_EQ(r.stop, StopReason::residual) << r.message;
    EXPECT_GT(r.convex_steps, 0);
    Eigen::VectorXd g;
    problem.value(x, &g);
    const minimizers::Certificate c = minimizers::certify(problem, x, g);
    EXPECT_EQ(c.minimum, minimizers::Minimum::verified) << c.note;
    energies.push_back(r.energy);
  }
  EXPECT_NEAR(energies[0] / energies[1], 1.0, 1e-9);
}
