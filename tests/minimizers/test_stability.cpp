// Stability (minimizers/stability.hpp): the lowest non-rigid eigenpairs of the exact Hessian by
// shift-invert Lanczos through CHOLMOD, against the dense spectrum of the Hessian restricted to
// the complement of the rigid modes, on small networks.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SparseCore>
#include <chrono>
#include <cstdio>
#include <random>

#include "base/error.hpp"
#include "core/energy.hpp"
#include "mesh/generators.hpp"
#include "minimizers/newton.hpp"
#include "minimizers/stability.hpp"
#include "tests/core/networks.hpp"

using namespace erythro;
using minimizers::Eigenpairs;
using minimizers::EnergyProblem;
using minimizers::RigidModes;

namespace {

struct Scene {
  mesh::Surface s;
  core::Parameters p;
};

// A few hundred junctions on a sphere of radius 1 um, coarse-grained tweezers parameters.
Scene small_scene(uint64_t seed, core::BendingModel bending = core::BendingModel::eq4) {
  Scene sc;
  sc.s = mesh::decimate(mesh::icosphere(3, 1000.0), 200, seed);  // 442 junctions
  sc.p = core::Parameters::tweezers().coarse_grained(test_support::mean_link_length(sc.s));
  sc.p.bending = bending;
  return sc;
}

// The equilibrium reached by Newton from a perturbed start.
Eigen::VectorXd relaxed(const minimizers::Problem& problem, const mesh::Points& start) {
  minimizers::NewtonOptions no;
  no.tolerances.residual_rms_pN = 1e-9;
  minimizers::Newton newton(no);
  Eigen::VectorXd x = minimizers::flat(start);
  const minimizers::Report r = newton.minimize(problem, x);
  EXPECT_EQ(r.stop, minimizers::StopReason::residual) << r.message;
  return x;
}

// The dense reference: the spectrum of P H P on range(P), ascending: the eigenvalues of
// B^T H B for an orthonormal basis B of range(P) (the last columns of the full QR of Q). No
// shift: a shift above the whole spectrum (the dense low-rank part of the constraints makes it
// large) would cost the small eigenvalues their accuracy.
Eigen::VectorXd dense_spectrum(const minimizers::Problem& problem, const Eigen::VectorXd& x,
                               const Eigen::MatrixXd& Q) {
  core::Hessian H;
  EXPECT_TRUE(problem.hessian(x, H, core::HessianKind::exact));
  const Eigen::MatrixXd Hd = H.dense();
  const Eigen::Index n = Hd.rows(), r = Q.cols();
  if (r == 0) return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Hd).eigenvalues();
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(Q);
  const Eigen::MatrixXd full = qr.householderQ();
  const Eigen::MatrixXd B = full.rightCols(n - r);
  const Eigen::MatrixXd A = B.transpose() * Hd * B;
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A, Eigen::EigenvaluesOnly).eigenvalues();
}

// Largest |lambda_i - dense_i| over max(|dense_i|, 1e-3 |dense_last|): relative, with a floor for
// an eigenvalue at rounding level (a symmetry's zero mode).
double eigenvalue_error(const Eigenpairs& e, const Eigen::VectorXd& dense) {
  const Eigen::Index k = e.values.size();
  double worst = 0;
  for (Eigen::Index i = 0; i < k; ++i) {
    const double scale = std::max(std::abs(dense[i]), 1e-3 * std::abs(dense[k - 1]));
    worst = std::max(worst, std::abs(e.values[i] - dense[i]) / scale);
  }
  return worst;
}

// Orthonormality and the projected residual ||P (H v - lambda v)||, largest over the pairs.
void expect_orthonormal(const Eigenpairs& e) {
  const Eigen::Index k = e.vectors.cols();
  EXPECT_LT((e.vectors.transpose() * e.vectors - Eigen::MatrixXd::Identity(k, k)).norm(), 1e-10);
}
double projected_residual(const minimizers::Problem& problem, const Eigen::VectorXd& x,
                          const Eigenpairs& e, const Eigen::MatrixXd& Q) {
  core::Hessian H;
  EXPECT_TRUE(problem.hessian(x, H, core::HessianKind::exact));
  double worst = 0;
  for (Eigen::Index j = 0; j < e.vectors.cols(); ++j) {
    Eigen::VectorXd r = H.apply(e.vectors.col(j)) - e.values[j] * e.vectors.col(j);
    r -= Q * (Q.transpose() * r);
    worst = std::max(worst, r.norm());
  }
  return worst;
}

void print(const char* what, const Eigenpairs& e, const Eigen::VectorXd& dense) {
  std::printf(
      "%s: %d rigid modes excluded, shift %.3e, %d factorizations, %d restarts, %d solves, "
      "%.3f s\n  lowest:",
      what, e.rigid_modes, e.shift, e.factorizations, e.iterations, e.operations, e.wall_s);
  for (Eigen::Index i = 0; i < e.values.size(); ++i) std::printf(" %.6e", e.values[i]);
  std::printf("\n  dense: ");
  for (Eigen::Index i = 0; i < e.values.size(); ++i) std::printf(" %.6e", dense[i]);
  const double res = *std::max_element(e.residuals.begin(), e.residuals.end());
  std::printf(
      "\n  relative error vs dense %.2e, max residual |Hv - lv| %.2e pN/nm, rigid overlap "
      "%.2e\n",
      eigenvalue_error(e, dense), res, e.rigid_overlap);
}

}  // namespace

TEST(Stability, RelaxedSphereIsStableAndMatchesTheDenseSpectrum) {
  for (const auto bending : {core::BendingModel::eq4, core::BendingModel::eq15}) {
    const Scene sc = small_scene(1, bending);
    const core::Energy e(sc.s.topology, sc.p, sc.s.x);
    const EnergyProblem problem(e);
    const Eigen::VectorXd x =
        relaxed(problem, test_support::perturbed(sc.s.x, 0.05 * sc.p.L0_nm, 11));
    const int count = 8;
    const Eigenpairs ev = minimizers::lowest_eigenpairs(problem, x, count);
    const Eigen::MatrixXd Q = minimizers::rigid_modes(x, true);
    const Eigen::VectorXd dense = dense_spectrum(problem, x, Q);
    print(bending == core::BendingModel::eq4 ? "relaxed sphere, Eq. 4" : "relaxed sphere, Eq. 15",
          ev, dense);
    EXPECT_EQ(ev.rigid_modes, 6);
    ASSERT_EQ(ev.values.size(), count);
    EXPECT_LT(eigenvalue_error(ev, dense), 1e-8);
    EXPECT_GT(ev.values[0], 0) << "the relaxed sphere is a local minimum";
    EXPECT_LT(ev.shift, ev.values[0]);
    EXPECT_LT(ev.rigid_overlap, 1e-10);
    expect_orthonormal(ev);
    // At an equilibrium without loads H Q = 0: the eigenpairs are H's own.
    for (double r : ev.residuals) EXPECT_LT(r, 1e-8 * dense[count - 1]);
  }
}

TEST(Stability, CompressedNetworkHasNegativeModes) {
  // The relaxed sphere shrunk by 20%: every link compressed (negative transverse stiffness V'/L),
  // every plaquette pushing outward (dE/dA < 0); the surface crumples. Not an equilibrium, so H
  // couples the rotations to the rest: the residual that vanishes is the projected one.
  Scene sc = small_scene(2);
  sc.p.scale_bending = 0;
  const core::Energy e(sc.s.topology, sc.p, sc.s.x);
  const EnergyProblem problem(e);
  const Eigen::VectorXd x =
      0.8 * relaxed(problem, test_support::perturbed(sc.s.x, 0.05 * sc.p.L0_nm, 12));
  const int count = 6;
  const Eigenpairs ev = minimizers::lowest_eigenpairs(problem, x, count);
  const Eigen::MatrixXd Q = minimizers::rigid_modes(x, true);
  const Eigen::VectorXd dense = dense_spectrum(problem, x, Q);
  print("compressed sphere", ev, dense);
  EXPECT_EQ(ev.rigid_modes, 6);
  EXPECT_LT(eigenvalue_error(ev, dense), 1e-8);
  EXPECT_LT(ev.values[0], 0) << "the compressed network is not a minimum";
  EXPECT_LT(dense[0], 0);
  EXPECT_LT(ev.shift, ev.values[0]);
  EXPECT_GT(ev.factorizations, 1) << "S - sigma I is indefinite at the first shift";
  EXPECT_LT(ev.rigid_overlap, 1e-10);
  expect_orthonormal(ev);
  EXPECT_LT(projected_residual(problem, x, ev, Q), 1e-8 * std::abs(dense[count - 1]));
}

TEST(Stability, WithLoadsAlongXTheRotationAboutXIsExcludedToo) {
  const Scene sc = small_scene(3);
  const std::vector<core::PointLoad> loads = core::tweezers_loads(sc.s.x, 30.0);
  const core::Energy e(sc.s.topology, sc.p, sc.s.x, loads);
  const EnergyProblem problem(e);
  const Eigen::VectorXd x =
      relaxed(problem, test_support::perturbed(sc.s.x, 0.05 * sc.p.L0_nm, 13));
  const int count = 6;
  // The loads (all along x) keep one symmetry: rotation about the x axis, a zero mode of the
  // loaded equilibrium. The rotations about y and z turn the cell against the loads: positive.
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (Eigen::Index v = 0; v < x.size() / 3; ++v) c += x.segment<3>(3 * v);
  c /= static_cast<double>(x.size() / 3);
  Eigen::VectorXd axis_rotation(x.size());
  for (Eigen::Index v = 0; v < x.size() / 3; ++v)
    axis_rotation.segment<3>(3 * v) = Eigen::Vector3d::UnitX().cross(x.segment<3>(3 * v) - c);
  axis_rotation.normalize();
  // Translations only: the rotation about x is the lowest mode, zero to rounding.
  minimizers::StabilityOptions translations;
  translations.rigid = RigidModes::translations;
  const Eigenpairs ev3 = minimizers::lowest_eigenpairs(problem, x, count, translations);
  const Eigen::VectorXd dense3 = dense_spectrum(problem, x, minimizers::rigid_modes(x, false));
  print("stretched by 30 pN, translations excluded", ev3, dense3);
  EXPECT_EQ(ev3.rigid_modes, 3);
  EXPECT_LT(eigenvalue_error(ev3, dense3), 1e-8);
  std::printf("  |v0 . rotation about x| = %.9f, lambda0 / lambda1 = %.2e\n",
              std::abs(ev3.vectors.col(0).dot(axis_rotation)), ev3.values[0] / ev3.values[1]);
  EXPECT_NEAR(std::abs(ev3.vectors.col(0).dot(axis_rotation)), 1.0, 1e-6);
  EXPECT_LT(std::abs(ev3.values[0]), 1e-6 * ev3.values[1]);
  EXPECT_GT(ev3.values[1], 0);
  // Automatic: the free rotation about x goes with the translations (free_rotation_axes), and
  // the rest is the spectrum of P H P for those four modes.
  EXPECT_EQ(minimizers::free_rotation_axes(e).size(), 1u);
  const Eigenpairs ev = minimizers::lowest_eigenpairs(problem, x, count);
  const Eigen::MatrixXd Q =
      minimizers::rigid_modes(x, std::vector<Eigen::Vector3d>{Eigen::Vector3d::UnitX()});
  const Eigen::VectorXd dense = dense_spectrum(problem, x, Q);
  print("stretched by 30 pN, translations and rotation about x excluded", ev, dense);
  EXPECT_EQ(ev.rigid_modes, 4);
  EXPECT_LT(eigenvalue_error(ev, dense), 1e-8);
  EXPECT_LT(ev.rigid_overlap, 1e-10);
  expect_orthonormal(ev);
  for (double r : ev.residuals) EXPECT_LT(r, 1e-8 * dense[count - 1]);
  EXPECT_NEAR(ev.values[0], ev3.values[1], 1e-8 * ev3.values[1]);
  EXPECT_GT(ev.values[0], 0);
  // Asked to exclude all rotations, the turns against the loads go as well.
  minimizers::StabilityOptions all;
  all.rigid = RigidModes::translations_and_rotations;
  const Eigenpairs ev6 = minimizers::lowest_eigenpairs(problem, x, count, all);
  const Eigen::VectorXd dense6 = dense_spectrum(problem, x, minimizers::rigid_modes(x, true));
  EXPECT_EQ(ev6.rigid_modes, 6);
  EXPECT_LT(eigenvalue_error(ev6, dense6), 1e-8);
  EXPECT_GT(ev6.values[0], 0);
}

namespace {
// A Problem that is not an EnergyProblem: RigidModes::automatic cannot tell its symmetries.
class Forwarding : public minimizers::Problem {
 public:
  explicit Forwarding(const EnergyProblem& p) : p_(p) {}
  int dimension() const override { return p_.dimension(); }
  double value(const Eigen::VectorXd& x, Eigen::VectorXd* g) const override {
    return p_.value(x, g);
  }
  bool hessian(const Eigen::VectorXd& x, core::Hessian& H, core::HessianKind k) const override {
    return p_.hessian(x, H, k);
  }

 private:
  const EnergyProblem& p_;
};
}  // namespace

namespace {
// A quadratic whose Hessian is known: S tridiagonal positive definite (eigenvalues in [1, 4]),
// plus an indefinite low-rank part U C U^T that pulls one direction to about -40. The LL^T of
// S - sigma I exists at every sigma < 1, so only the inertia check can say that sigma is not
// below the spectrum.
class IndefiniteQuadratic : public minimizers::Problem {
 public:
  explicit IndefiniteQuadratic(int n) : n_(n) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    U_.resize(n, 2);
    for (int i = 0; i < U_.size(); ++i) U_.data()[i] = u(rng);
    U_.colwise().normalize();
    C_ << -40, 3, 3, 2;
  }
  int dimension() const override { return n_; }
  double value(const Eigen::VectorXd& x, Eigen::VectorXd* g) const override {
    core::Hessian H;
    hessian(x, H, core::HessianKind::exact);
    if (g) *g = H.apply(x);
    return 0.5 * x.dot(H.apply(x));
  }
  bool hessian(const Eigen::VectorXd&, core::Hessian& H, core::HessianKind) const override {
    std::vector<Eigen::Triplet<double>> t;
    for (int i = 0; i < n_; ++i) {
      t.emplace_back(i, i, 2.5 + 0.5 * std::sin(i));
      if (i + 1 < n_) t.emplace_back(i, i + 1, -0.5);
    }
    H.sparse.resize(n_, n_);
    H.sparse.setFromTriplets(t.begin(), t.end());
    H.U = U_;
    H.C = C_;
    return true;
  }

 private:
  int n_;
  Eigen::MatrixXd U_;
  Eigen::Matrix2d C_;
};
}  // namespace

TEST(Stability, InertiaPutsTheShiftBelowAnIndefiniteLowRankPart) {
  const IndefiniteQuadratic problem(60);
  const Eigen::VectorXd x = minimizers::flat(
      test_support::perturbed(mesh::Points::Zero(3, 20), 1.0, 5));  // only shapes the rotations
  for (const RigidModes rigid : {RigidModes::none, RigidModes::translations_and_rotations}) {
    minimizers::StabilityOptions o;
    o.rigid = rigid;
    const Eigenpairs ev = minimizers::lowest_eigenpairs(problem, x, 4, o);
    const bool rot = rigid != RigidModes::none;
    const Eigen::VectorXd dense =
        dense_spectrum(problem, x, rot ? minimizers::rigid_modes(x, true) : Eigen::MatrixXd(60, 0));
    print(rot ? "indefinite quadratic, rigid modes out" : "indefinite quadratic", ev, dense);
    EXPECT_EQ(ev.rigid_modes, rot ? 6 : 0);
    EXPECT_LT(eigenvalue_error(ev, dense), 1e-8);
    EXPECT_LT(ev.values[0], -10);
    EXPECT_LT(ev.shift, ev.values[0]);
    EXPECT_GT(ev.factorizations, 1);
    expect_orthonormal(ev);
  }
}

TEST(Stability, FailsLoudly) {
  const Scene sc = small_scene(4);
  const core::Energy e(sc.s.topology, sc.p, sc.s.x);
  const EnergyProblem problem(e);
  const Eigen::VectorXd x = minimizers::flat(sc.s.x);
  const int n = problem.dimension();
  EXPECT_THROW(minimizers::lowest_eigenpairs(problem, x, 0), Error);
  EXPECT_THROW(minimizers::lowest_eigenpairs(problem, x, n - 6), Error);
  EXPECT_THROW(minimizers::lowest_eigenpairs(problem, x.head(n - 3), 4), Error);
  // Outside the domain: a link beyond Lmax.
  mesh::Points bad = sc.s.x;
  bad.col(0) *= 10;
  try {
    minimizers::lowest_eigenpairs(problem, minimizers::flat(bad), 4);
    ADD_FAILURE() << "no error outside the domain";
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("outside the energy's domain"), std::string::npos)
        << err.what();
  }
  // A generic Problem must say which rigid modes to exclude.
  const Forwarding generic(problem);
  EXPECT_THROW(minimizers::lowest_eigenpairs(generic, x, 4), Error);
  minimizers::StabilityOptions o;
  o.rigid = RigidModes::translations_and_rotations;
  const Eigenpairs a = minimizers::lowest_eigenpairs(generic, x, 4, o);
  const Eigenpairs b = minimizers::lowest_eigenpairs(problem, x, 4);
  EXPECT_LT((a.values - b.values).norm(), 1e-12 * b.values.norm());
  // Lanczos that cannot converge: one restart, a minimal basis, an unreachable tolerance.
  minimizers::StabilityOptions hard;
  hard.max_restarts = 1;
  hard.ncv = 5;
  hard.tolerance = 1e-16;
  try {
    minimizers::lowest_eigenpairs(problem, x, 4, hard);
    ADD_FAILURE() << "no error without convergence";
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("Lanczos converged"), std::string::npos) << err.what();
  }
}

// The paper's network (28,673 junctions, the tweezers set at L0 = 75 nm): a timing print, not a
// test with a threshold. Run with --gtest_also_run_disabled_tests.
TEST(Stability, DISABLED_PaperNetworkTiming) {
  using Clock = std::chrono::steady_clock;
  const mesh::Surface ico = mesh::icosphere(6, mesh::Eq14Surface::sphere().R);
  const mesh::Surface s = mesh::reorder_for_locality(mesh::decimate(ico, 12289, 1));
  ASSERT_EQ(s.topology.num_vertices(), 28673);
  const core::Parameters p = core::Parameters::tweezers();
  const core::Energy e(s.topology, p, s.x);
  const EnergyProblem problem(e);
  auto t0 = Clock::now();
  minimizers::NewtonOptions no;
  no.tolerances.residual_rms_pN = 1e-6;
  minimizers::Newton newton(no);
  Eigen::VectorXd x = minimizers::flat(s.x);
  const minimizers::Report r = newton.minimize(problem, x);
  std::printf("relaxed in %.1f s (%d Newton steps): %s\n",
              std::chrono::duration<double>(Clock::now() - t0).count(), r.iterations,
              r.message.c_str());
  for (int count : {1, 10}) {
    const Eigenpairs ev = minimizers::lowest_eigenpairs(problem, x, count);
    std::printf(
        "28,673 junctions (3N = %d), %d lowest: %.1f s, shift %.3e, %d factorizations, "
        "%d restarts, %d solves, rigid overlap %.1e\n",
        problem.dimension(), count, ev.wall_s, ev.shift, ev.factorizations, ev.iterations,
        ev.operations, ev.rigid_overlap);
    for (int i = 0; i < count; ++i)
      std::printf("  lambda %d = %.6e pN/nm, residual %.2e\n", i, ev.values[i], ev.residuals[i]);
    EXPECT_LT(ev.rigid_overlap, 1e-10);
  }
}
