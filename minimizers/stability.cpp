#include "minimizers/stability.hpp"

#include <Spectra/SymEigsShiftSolver.h>

#include <Eigen/CholmodSupport>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "mesh/error.hpp"

namespace erythro::minimizers {

namespace {

using Clock = std::chrono::steady_clock;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// The shift-inverted operator, in Spectra's interface: op(b) = P (P H P - sigma I)^-1 P b on
// range(P), P = I - Q Q^T (see stability.hpp). B = H - sigma I = K + Ut diag(s) Ut^T, K = S -
// sigma I factorized by CHOLMOD, U C U^T = Ut diag(s) Ut^T with s = +-1 (C diagonalized, its null
// part dropped, |eigenvalues|^(1/2) folded into Ut: the Woodbury matrix below is then well
// scaled). Woodbury: B^-1 = K^-1 - W M^-1 W^T with W = K^-1 Ut, M = diag(s) + Ut^T W.
class ShiftInvert {
 public:
  using Scalar = double;
  enum class Status { ok, not_positive_definite, above_spectrum };

  ShiftInvert(const core::Hessian& H, const Eigen::MatrixXd& Q) : H_(H), Q_(Q) {
    llt_.cholmod().print = 0;  // a failed factorization is handled (a lower shift), not printed
    if (H.U.cols() > 0) {
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (H.C + H.C.transpose()));
      const Eigen::VectorXd& e = es.eigenvalues();
      const double big = e.cwiseAbs().maxCoeff();
      std::vector<int> keep;
      for (int i = 0; i < e.size(); ++i)
        if (std::abs(e[i]) > 1e-14 * big) keep.push_back(i);
      Ut_.resize(H.U.rows(), static_cast<int>(keep.size()));
      s_.resize(static_cast<int>(keep.size()));
      for (int j = 0; j < static_cast<int>(keep.size()); ++j) {
        const double ev = e[keep[j]];
        Ut_.col(j) = std::sqrt(std::abs(ev)) * (H.U * es.eigenvectors().col(keep[j]));
        s_[j] = ev > 0 ? 1.0 : -1.0;
      }
    }
  }
  ShiftInvert(const ShiftInvert&) = delete;
  ShiftInvert& operator=(const ShiftInvert&) = delete;

  // Factorizes at sigma and checks by inertia that sigma is below the spectrum of P H P on
  // range(P). With K positive definite (LL^T exists), Sylvester's law of inertia through the
  // Schur complements of [[K, Ut], [Ut^T, -diag(s)]] and [[B, Q], [Q^T, 0]] gives
  //   neg(B) = pos(M) - pos(diag(s)),   neg(P H P - sigma I on range(P)) = neg(B) + pos(G) - r,
  // G = Q^T B^-1 Q (r x r). A (near-)singular M or G (B or the restricted operator singular to
  // rounding) counts as above the spectrum too.
  Status factorize(double sigma) {
    if (!analysed_) {
      llt_.analyzePattern(H_.sparse);
      analysed_ = true;
    }
    llt_.setShift(-sigma);
    llt_.factorize(H_.sparse);
    if (llt_.info() != Eigen::Success) return Status::not_positive_definite;
    sigma_ = sigma;
    int negative = 0;
    // Positive eigenvalues of a small symmetric matrix and its inverse; -1 if near-singular.
    auto inertia = [](const Eigen::MatrixXd& A, Eigen::MatrixXd& inverse) {
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (A + A.transpose()));
      const Eigen::VectorXd& e = es.eigenvalues();
      if (!e.allFinite() || e.cwiseAbs().minCoeff() <= 1e-13 * e.cwiseAbs().maxCoeff()) return -1;
      inverse = es.eigenvectors() * e.cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
      return static_cast<int>((e.array() > 0).count());
    };
    if (Ut_.cols() > 0) {
      W_ = llt_.solve(Ut_);
      const Eigen::MatrixXd M = Eigen::MatrixXd(s_.asDiagonal()) + Ut_.transpose() * W_;
      const int pos = inertia(M, Minv_);
      if (pos < 0) return Status::above_spectrum;
      negative += pos - static_cast<int>((s_.array() > 0).count());
    }
    if (Q_.cols() > 0) {
      Y_ = apply_Binv(Q_);
      const int pos = inertia(Q_.transpose() * Y_, Ginv_);
      if (pos < 0) return Status::above_spectrum;
      negative += pos - static_cast<int>(Q_.cols());
    }
    return negative > 0 ? Status::above_spectrum : Status::ok;
  }

  Eigen::Index rows() const { return H_.sparse.rows(); }
  // Spectra sets the shift it was given; the factorization is already at it.
  void set_shift(double sigma) {
    if (sigma != sigma_)
      throw Error("stability: shift-invert operator factorized at another shift");
  }
  void perform_op(const double* in, double* out) const {
    const Eigen::Index n = rows();
    Eigen::VectorXd b = Eigen::Map<const Eigen::VectorXd>(in, n);
    if (Q_.cols() > 0) b -= Q_ * (Q_.transpose() * b);
    Eigen::VectorXd y = apply_Binv(b);
    if (Q_.cols() > 0) {
      y -= Y_ * (Ginv_ * (Q_.transpose() * y));
      y -= Q_ * (Q_.transpose() * y);  // exact arithmetic leaves y in range(P) already
    }
    Eigen::Map<Eigen::VectorXd>(out, n) = y;
  }

 private:
  Eigen::MatrixXd apply_Binv(const Eigen::MatrixXd& r) const {
    Eigen::MatrixXd y = llt_.solve(r);
    if (Ut_.cols() > 0) y -= W_ * (Minv_ * (W_.transpose() * r));
    return y;
  }

  const core::Hessian& H_;
  const Eigen::MatrixXd& Q_;
  Eigen::MatrixXd Ut_;
  Eigen::VectorXd s_;
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Upper> llt_;
  bool analysed_ = false;
  double sigma_ = 0;
  Eigen::MatrixXd W_, Minv_, Y_, Ginv_;
};

}  // namespace

Eigen::MatrixXd rigid_modes(const Eigen::VectorXd& x, bool rotations) {
  const Eigen::Index n = x.size(), nv = n / 3;
  if (n % 3 != 0 || nv < 3) throw Error("rigid modes: positions must be 3N, N >= 3");
  const int r = rotations ? 6 : 3;
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(n, r);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (Eigen::Index v = 0; v < nv; ++v) centroid += x.segment<3>(3 * v);
  centroid /= static_cast<double>(nv);
  for (Eigen::Index v = 0; v < nv; ++v) {
    for (int c = 0; c < 3; ++c) R(3 * v + c, c) = 1.0;
    if (rotations) {
      const Eigen::Vector3d d = x.segment<3>(3 * v) - centroid;
      for (int c = 0; c < 3; ++c) R.block<3, 1>(3 * v, 3 + c) = Eigen::Vector3d::Unit(c).cross(d);
    }
  }
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(R);
  const Eigen::VectorXd diag = qr.matrixQR().topRows(r).diagonal().cwiseAbs();
  if (!(diag.minCoeff() > 1e-12 * diag.maxCoeff()))
    throw Error("rigid modes: the positions are collinear, the rotations are not independent");
  return qr.householderQ() * Eigen::MatrixXd::Identity(n, r);
}

Eigenpairs lowest_eigenpairs(const Problem& problem, const Eigen::VectorXd& x, int count,
                             const StabilityOptions& o) {
  const auto t_start = Clock::now();
  const int n = problem.dimension();
  if (x.size() != n)
    throw Error("stability: the configuration has " + std::to_string(x.size()) +
                " coordinates, the problem " + std::to_string(n));
  const auto* energy_problem = dynamic_cast<const EnergyProblem*>(&problem);
  bool translations = true, rotations = false;
  switch (o.rigid) {
    case RigidModes::automatic:
      if (!energy_problem)
        throw Error("stability: RigidModes::automatic needs an EnergyProblem; say which modes");
      rotations = energy_problem->energy().loads().empty();
      break;
    case RigidModes::none:
      translations = false;
      break;
    case RigidModes::translations:
      break;
    case RigidModes::translations_and_rotations:
      rotations = true;
      break;
  }
  const Eigen::MatrixXd Q = translations ? rigid_modes(x, rotations) : Eigen::MatrixXd(n, 0);
  const int r = static_cast<int>(Q.cols()), dim = n - r;
  const int ncv = o.ncv > 0 ? o.ncv : std::min(std::max(2 * count + 1, count + 20), dim);
  if (count < 1 || ncv <= count || ncv > dim)
    throw Error("stability: " + std::to_string(count) + " eigenpairs with a Lanczos basis of " +
                std::to_string(ncv) + " asked in a space of dimension " + std::to_string(dim) +
                " (need 1 <= count < ncv <= dimension)");

  core::Hessian H;
  if (!problem.hessian(x, H, core::HessianKind::exact)) {
    std::string why;
    if (energy_problem) why = core::describe_infeasibility(energy_problem->energy(), points(x));
    throw Error("stability: the configuration is outside the energy's domain" +
                (why.empty() ? std::string() : ": " + why));
  }
  if (!Eigen::Map<const Eigen::VectorXd>(H.sparse.valuePtr(), H.sparse.nonZeros()).allFinite() ||
      !H.U.allFinite() || !H.C.allFinite())
    throw Error("stability: the Hessian is not finite at this configuration");

  Eigenpairs out;
  out.rigid_modes = r;
  ShiftInvert op(H, Q);
  const double mean_diag = [&] {
    const double m = H.sparse.diagonal().cwiseAbs().mean();
    return m > 0 ? m : 1.0;
  }();
  // Lower the shift until the factorization exists and the inertia puts sigma below the
  // (non-rigid) spectrum.
  double sigma = -o.initial_shift * mean_diag;
  ShiftInvert::Status status = ShiftInvert::Status::not_positive_definite;
  for (int attempt = 0; attempt < o.max_shift_tries; ++attempt, sigma *= 10) {
    ++out.factorizations;
    if ((status = op.factorize(sigma)) == ShiftInvert::Status::ok) break;
  }
  if (status != ShiftInvert::Status::ok)
    throw Error("stability: no shift down to " + num(sigma / 10) +
                " pN/nm lies below the spectrum with a positive-definite S - sigma I (" +
                std::to_string(out.factorizations) + " factorizations)");
  out.shift = sigma;

  Spectra::SymEigsShiftSolver<ShiftInvert> eigs(op, count, ncv, sigma);
  Eigen::VectorXd v0(n);
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> uniform(-0.5, 0.5);
  for (int i = 0; i < n; ++i) v0[i] = uniform(rng);
  if (r > 0) v0 -= Q * (Q.transpose() * v0);
  eigs.init(v0.data());
  const Eigen::Index converged = eigs.compute(Spectra::SortRule::LargestMagn, o.max_restarts,
                                              o.tolerance, Spectra::SortRule::SmallestAlge);
  out.iterations = static_cast<int>(eigs.num_iterations());
  out.operations = static_cast<int>(eigs.num_operations());
  if (eigs.info() != Spectra::CompInfo::Successful)
    throw Error("stability: Lanczos converged " + std::to_string(converged) + " of " +
                std::to_string(count) + " eigenpairs in " + std::to_string(o.max_restarts) +
                " restarts (shift " + num(sigma) + " pN/nm, tolerance " + num(o.tolerance) +
                "); try a larger ncv");

  // Rayleigh-Ritz on the span of the Lanczos vectors: re-orthonormalized (a zero mode next to
  // sigma makes the inverted spectrum span many decades, and the other Ritz vectors lose
  // orthogonality to ~1e-10), then the eigenpairs of V^T H V, ascending. The values are Rayleigh
  // quotients, second-order accurate in the vectors.
  const Eigen::MatrixXd V0 = eigs.eigenvectors();
  const Eigen::MatrixXd V = Eigen::HouseholderQR<Eigen::MatrixXd>(V0).householderQ() *
                            Eigen::MatrixXd::Identity(n, count);
  Eigen::MatrixXd HV(n, count);
  for (int j = 0; j < count; ++j) HV.col(j) = H.apply(V.col(j));
  const Eigen::MatrixXd T = V.transpose() * HV;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ritz(0.5 * (T + T.transpose()));
  out.values = ritz.eigenvalues();
  out.vectors = V * ritz.eigenvectors();
  HV = HV * ritz.eigenvectors();
  out.residuals.resize(count);
  for (int j = 0; j < count; ++j) {
    out.residuals[j] = (HV.col(j) - out.values[j] * out.vectors.col(j)).norm();
    if (r > 0)
      out.rigid_overlap = std::max(out.rigid_overlap, (Q.transpose() * out.vectors.col(j)).norm());
  }
  out.wall_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  return out;
}

}  // namespace erythro::minimizers
