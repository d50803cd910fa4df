// The certified ending (minimizers/certify.hpp): the inertia of the shifted Hessian against
// dense eigenvalues, the verdict and lowest eigenvalue against the dense spectrum, and a
// constructed saddle that no solver may report as converged.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <cstdio>
#include <map>

#include "core/energy.hpp"
#include "core/units.hpp"
#include "minimizers/certify.hpp"
#include "minimizers/cgmd.hpp"
#include "minimizers/fire.hpp"
#include "minimizers/hessian_factor.hpp"
#include "minimizers/lbfgs.hpp"
#include "minimizers/newton.hpp"
#include "tests/core/networks.hpp"

using namespace erythro;
using namespace erythro::minimizers;

namespace {

// The spectrum of P H P on range(P), ascending (B^T H B for an orthonormal basis B of range(P)).
Eigen::VectorXd dense_spectrum(const core::Hessian& H, const Eigen::MatrixXd& Q) {
  const Eigen::MatrixXd Hd = H.dense();
  const Eigen::Index n = Hd.rows(), r = Q.cols();
  Eigen::MatrixXd B = Eigen::MatrixXd::Identity(n, n);
  if (r > 0) {
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(Q);
    B = (qr.householderQ() * Eigen::MatrixXd::Identity(n, n)).rightCols(n - r);
  }
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(B.transpose() * Hd * B,
                                                        Eigen::EigenvaluesOnly)
      .eigenvalues();
}

Eigen::VectorXd relaxed(const Problem& problem, Eigen::VectorXd x) {
  NewtonOptions o;
  o.tolerances.residual_rms_pN = 1e-10;
  const Report r = Newton(o).minimize(problem, x);
  EXPECT_TRUE(stationary(r.stop)) << r.message;
  return x;
}

struct Net {
  test_support::SmallNetwork n;
  std::unique_ptr<core::Energy> energy;
};
// The decimation (CGAL) is the slow part: each network is made once.
const test_support::SmallNetwork& network(uint64_t seed) {
  static std::map<uint64_t, test_support::SmallNetwork> made;
  auto it = made.find(seed);
  if (it == made.end()) it = made.emplace(seed, test_support::small_network(seed)).first;
  return it->second;
}
Net net(uint64_t seed, core::BendingModel bending, double force_pN) {
  Net s;
  s.n = network(seed);
  s.n.p.bending = bending;
  s.energy = std::make_unique<core::Energy>(
      s.n.s.topology, s.n.p, s.n.s.x,
      force_pN > 0 ? core::tweezers_loads(s.n.s.x, force_pN) : std::vector<core::PointLoad>{});
  return s;
}

// Eq. 1 plus a double well along one shape mode v of a minimum x*: phi(s) = -c s^2/2 + d s^4/4,
// s = v . (x - x*). x* stays stationary, but its curvature along v becomes lambda_v - c < 0: a
// saddle, with two minima at s = +-sqrt((c - lambda_v) / d), each lower by (c - lambda_v)^2 /
// (4 d). v is orthogonal to the rigid modes. A turn of the whole cell would reach the wells
// at no cost in Eq. 1 (s changes at second order in the angle), so the rotations q_j of x* are
// pinned, k/2 (q_j . (x - x*))^2: positive curvature along them, nothing at x* itself.
class SaddleProblem : public EnergyProblem {
 public:
  SaddleProblem(const core::Energy& e, Eigen::VectorXd xs, Eigen::VectorXd v, double c, double d,
                double k)
      : EnergyProblem(e), xs_(std::move(xs)), v_(std::move(v)), c_(c), d_(d), k_(k) {
    rot_ = rigid_modes(xs_, true).rightCols(3);
  }
  double value(const Eigen::VectorXd& x, Eigen::VectorXd* g) const override {
    const double f = EnergyProblem::value(x, g);
    if (!std::isfinite(f)) return f;
    const double s = v_.dot(x - xs_);
    const Eigen::Vector3d r = rot_.transpose() * (x - xs_);
    if (g) *g += (-c_ * s + d_ * s * s * s) * v_ + k_ * (rot_ * r);
    return f - 0.5 * c_ * s * s + 0.25 * d_ * s * s * s * s + 0.5 * k_ * r.squaredNorm();
  }
  bool hessian(const Eigen::VectorXd& x, core::Hessian& H, core::HessianKind kind) const override {
    if (!EnergyProblem::hessian(x, H, kind)) return false;
    const double s = v_.dot(x - xs_), k = -c_ + 3 * d_ * s * s;
    const Eigen::Index m = H.U.cols();
    H.U.conservativeResize(H.U.rows(), m + 4);
    H.U.col(m) = v_;
    H.U.rightCols(3) = rot_;
    Eigen::MatrixXd C = Eigen::MatrixXd::Zero(m + 4, m + 4);
    C.topLeftCorner(m, m) = H.C;
    C(m, m) = kind == core::HessianKind::convex ? std::max(k, 0.0) : k;
    C.bottomRightCorner(3, 3) = k_ * Eigen::Matrix3d::Identity();
    H.C = C;
    return true;
  }
  double s(const Eigen::VectorXd& x) const { return v_.dot(x - xs_); }

 private:
  Eigen::VectorXd xs_, v_;
  Eigen::MatrixXd rot_;
  double c_, d_, k_;
};

// The saddle of SaddleProblem built on the relaxed small network, and the well's data.
struct Saddle {
  Net s;
  Eigen::VectorXd xs;
  double lambda = 0, s_min = 0, depth = 0;
  std::unique_ptr<SaddleProblem> problem;
};
Saddle make_saddle(uint64_t seed) {
  Saddle sd{net(seed, core::BendingModel::eq4, 0.0), {}, 0, 0, 0, nullptr};
  const EnergyProblem plain(*sd.s.energy);
  sd.xs = relaxed(plain, flat(sd.s.n.s.x));
  const Eigenpairs modes = lowest_eigenpairs(plain, sd.xs, 1);
  sd.lambda = modes.values[0];
  const double c = 3 * sd.lambda;    // curvature along the mode: -2 lambda
  const double rms = 0.02 * 1000.0;  // well minima at an RMS junction displacement of 20 nm
  sd.s_min = rms * std::sqrt(static_cast<double>(sd.xs.size() / 3));
  const double d = (c - sd.lambda) / (sd.s_min * sd.s_min);
  sd.depth = (c - sd.lambda) * (c - sd.lambda) / (4 * d);
  sd.problem = std::make_unique<SaddleProblem>(*sd.s.energy, sd.xs, modes.vectors.col(0), c, d,
                                               100 * sd.lambda);
  return sd;
}

}  // namespace

// Haynsworth through the Woodbury and bordered Schur complements: the count of eigenvalues of
// P H P below -shift, for every shift and low-rank structure, equals the dense count. A
// compressed network (its reference 3% larger) has genuinely negative modes; Eq. 15 makes the
// low-rank middle matrix C indefinite; loads leave 4 rigid modes instead of 6.
TEST(Certify, InertiaCountsTheDenseEigenvaluesBelowTheShift) {
  for (const auto& [bending, force] :
       {std::pair{core::BendingModel::eq4, 0.0}, std::pair{core::BendingModel::eq15, 20.0}}) {
    Net s = net(5, bending, force);
    const core::Energy compressed(s.n.s.topology, s.n.p, 1.03 * s.n.s.x, s.energy->loads());
    for (const core::Energy* e : {static_cast<const core::Energy*>(s.energy.get()), &compressed}) {
      const EnergyProblem problem(*e);
      const Eigen::MatrixXd Q = free_rigid_modes(problem, flat(s.n.s.x), RigidModes::automatic);
      EXPECT_EQ(Q.cols(), force > 0 ? 4 : 6);
      core::Hessian H;
      ASSERT_TRUE(problem.hessian(flat(s.n.s.x), H, core::HessianKind::exact));
      const Eigen::VectorXd dense = dense_spectrum(H, Q);
      const double d = H.sparse.diagonal().cwiseAbs().mean();
      HessianFactor F;
      int checked = 0, with_negatives = 0;
      for (double rel : {1e-9, 1e-6, 1e-3, 1e-2, 0.1, 0.3, 1.0, 3.0}) {
        const double shift = rel * d;
        if (!F.factorize(H, shift, Q)) continue;  // S + shift I not positive definite
        const int below = static_cast<int>((dense.array() < -shift).count());
        EXPECT_EQ(F.negative_eigenvalues(), below)
            << core::to_string(bending) << ", F = " << force << " pN, shift " << shift;
        ++checked;
        with_negatives += below > 0;
      }
      EXPECT_GE(checked, 2);
    }
  }
  // A negative low-rank term (the saddle below): S is positive definite, H is not; exactly one
  // eigenvalue, -2 lambda, lies below the small shifts.
  const Saddle sd = make_saddle(11);
  core::Hessian H;
  ASSERT_TRUE(sd.problem->hessian(sd.xs, H, core::HessianKind::exact));
  const Eigen::MatrixXd Q = free_rigid_modes(*sd.problem, sd.xs, RigidModes::automatic);
  const Eigen::VectorXd dense = dense_spectrum(H, Q);
  EXPECT_NEAR(dense[0], -2 * sd.lambda, 1e-6 * sd.lambda);
  HessianFactor F;
  for (double shift : {1e-9, 1e-6, 0.5 * sd.lambda, 3 * sd.lambda}) {
    ASSERT_TRUE(F.factorize(H, shift, Q)) << shift;
    EXPECT_EQ(F.negative_eigenvalues(), shift < 2 * sd.lambda ? 1 : 0) << shift;
  }
}

// At a relaxed state the verdict is "verified" by the inertia at tau = 2 kBT / (N l^2), the
// reported lowest eigenvalue is the dense one, and the correction is the exact Newton step
// -(P H P + tau I)^-1 P g.
TEST(Certify, RelaxedStateIsAVerifiedMinimumWithTheDenseLowestEigenvalue) {
  for (double force : {0.0, 30.0}) {
    Net s = net(7, core::BendingModel::eq4, force);
    const EnergyProblem problem(*s.energy);
    const Eigen::VectorXd x =
        relaxed(problem, flat(test_support::perturbed(s.n.s.x, 0.05 * s.n.p.L0_nm, 3)));
    Eigen::VectorXd g;
    problem.value(x, &g);
    const Certificate c = certify(problem, x, g);
    ASSERT_EQ(c.minimum, Minimum::verified) << c.note;
    const Eigen::MatrixXd Q = free_rigid_modes(problem, x, RigidModes::automatic);
    core::Hessian H;
    problem.hessian(x, H, core::HessianKind::exact);
    const Eigen::VectorXd dense = dense_spectrum(H, Q);
    std::printf("F = %g pN: lowest %.6e pN/nm (dense %.6e), threshold %.3e, %s\n", force,
                c.lowest_eigenvalue, dense[0], c.threshold, c.note.c_str());
    EXPECT_NEAR(c.lowest_eigenvalue, dense[0], 1e-6 * dense[0]);
    // tau from its definition: N junctions, l the RMS distance from the centroid.
    const Eigen::Map<const Eigen::Matrix3Xd> p(x.data(), 3, x.size() / 3);
    const double l2 = (p.colwise() - p.rowwise().mean()).squaredNorm() / p.cols();
    EXPECT_NEAR(c.threshold, 2 * core::units::kBT / (p.cols() * l2), 1e-12 * c.threshold);
    EXPECT_EQ(c.rigid_modes, force > 0 ? 4 : 6);
    // The correction solves the shifted, projected Newton system.
    Eigen::MatrixXd Pm = Eigen::MatrixXd::Identity(x.size(), x.size()) - Q * Q.transpose();
    const Eigen::VectorXd lhs = Pm * (H.dense() * c.correction) + c.threshold * c.correction;
    EXPECT_LT((lhs + Pm * g).norm(), 1e-8 * (Pm * g).norm());
  }
}

// A stationary point that is not a minimum is never reported converged: every solver, started
// exactly on the saddle, stops there by its first-order test, the ending finds the negative
// mode, leaves along it and ends in one of the two minima (lower by the well's depth).
TEST(Certify, NoSolverReportsTheConstructedSaddleAsConverged) {
  const Saddle sd = make_saddle(11);
  const SaddleProblem& saddle = *sd.problem;
  const Eigen::VectorXd& xs = sd.xs;
  const double f0 = saddle.value(xs, nullptr), depth = sd.depth, s_min = sd.s_min;

  // 2e-6 pN: above L-BFGS's rounding floor here (about 1.2e-6 pN), below it the tenfold tighter
  // residual after an escape. A run that stops on rounding but meets the residual asked for is
  // certified all the same (the ending's rescue), which L-BFGS exercises here.
  Tolerances tol;
  tol.residual_rms_pN = 2e-6;
  tol.max_iterations = 200000;
  std::vector<Minimizer> solvers = {{"newton",
                                     [](const Problem& p, Eigen::VectorXd& x, const Tolerances& t) {
                                       NewtonOptions o;
                                       o.tolerances = t;
                                       return Newton(o).minimize(p, x);
                                     },
                                     true,
                                     {}},
                                    {"lbfgs",
                                     [](const Problem& p, Eigen::VectorXd& x, const Tolerances& t) {
                                       LbfgsOptions o;
                                       o.tolerances = t;
                                       return lbfgs(p, x, o);
                                     },
                                     false,
                                     {}},
                                    {"fire",
                                     [](const Problem& p, Eigen::VectorXd& x, const Tolerances& t) {
                                       FireOptions o;
                                       o.tolerances = t;
                                       return fire(p, x, o);
                                     },
                                     false,
                                     {}},
                                    {"cgmd",
                                     [](const Problem& p, Eigen::VectorXd& x, const Tolerances& t) {
                                       DampedCgmdOptions o;
                                       o.tolerances = t;
                                       o.tolerances.residual_rms_pN =
                                           std::max(t.residual_rms_pN, 1e-4);
                                       return damped_cgmd(p, x, o);
                                     },
                                     false,
                                     {}}};
  for (const Minimizer& m : solvers) {
    Eigen::VectorXd x = xs;
    // Without the check the saddle passes for converged: its residual is ~1e-10 pN.
    CertifyOptions skip;
    skip.verify = false;
    const Report unchecked = minimize_certified(saddle, x, m, tol, skip);
    EXPECT_TRUE(stationary(unchecked.stop)) << m.name << ": " << unchecked.message;
    EXPECT_EQ(unchecked.minimum, Minimum::unverified) << m.name;
    EXPECT_EQ((x - xs).norm(), 0.0) << m.name;
    const Report r = minimize_certified(saddle, x, m, tol);
    std::printf(
        "%s: %s, %d escapes, s = %.4g (well at +-%.4g), dE = %.6g (depth %.6g) pN nm, "
        "lowest %.3e\n",
        m.name.c_str(), to_string(r.minimum), r.escapes, saddle.s(x), s_min, r.energy - f0, depth,
        r.lowest_eigenvalue);
    std::printf("  %s\n", r.message.c_str());
    EXPECT_TRUE(converged(r)) << m.name << ": " << r.message;
    EXPECT_EQ(r.minimum, Minimum::verified) << m.name;
    EXPECT_GE(r.escapes, 1) << m.name;
    EXPECT_GT(r.lowest_eigenvalue, 0) << m.name;
    // In one of the wells, not on the saddle: |s| near s_min (the rest of the network relaxes
    // a little along with it), and lower by about the well's depth.
    EXPECT_NEAR(std::abs(saddle.s(x)) / s_min, 1.0, 0.05) << m.name;
    EXPECT_NEAR((f0 - r.energy) / depth, 1.0, 0.05) << m.name;
  }
}
