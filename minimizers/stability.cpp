#include "minimizers/stability.hpp"

#include <Spectra/SymEigsShiftSolver.h>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "base/error.hpp"
#include "base/format.hpp"
#include "minimizers/hessian_factor.hpp"

namespace erythro::minimizers {

namespace {

using Clock = std::chrono::steady_clock;

// The shift-inverted operator, in Spectra's interface: op(b) = P (P H P - sigma I)^-1 P b on
// range(P), P = I - Q Q^T (see stability.hpp), through a HessianFactor of H - sigma I.
class ShiftInvert {
 public:
  using Scalar = double;
  explicit ShiftInvert(const HessianFactor& factor) : factor_(factor) {}
  Eigen::Index rows() const { return factor_.rows(); }
  // Spectra sets the shift it was given; the factorization is already at it.
  void set_shift(double sigma) const {
    if (sigma != -factor_.shift())
      throw Error("stability: shift-invert operator factorized at another shift");
  }
  void perform_op(const double* in, double* out) const {
    const Eigen::Index n = rows();
    Eigen::Map<Eigen::VectorXd>(out, n) =
        factor_.solve_projected(Eigen::Map<const Eigen::VectorXd>(in, n));
  }

 private:
  const HessianFactor& factor_;
};

}  // namespace

Eigen::MatrixXd rigid_modes(const Eigen::VectorXd& x, const std::vector<Eigen::Vector3d>& axes) {
  const Eigen::Index n = x.size(), nv = n / 3;
  if (n % 3 != 0 || nv < 3) throw Error("rigid modes: positions must be 3N, N >= 3");
  const int r = 3 + static_cast<int>(axes.size());
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(n, r);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (Eigen::Index v = 0; v < nv; ++v) centroid += x.segment<3>(3 * v);
  centroid /= static_cast<double>(nv);
  for (Eigen::Index v = 0; v < nv; ++v) {
    for (int c = 0; c < 3; ++c) R(3 * v + c, c) = 1.0;
    const Eigen::Vector3d d = x.segment<3>(3 * v) - centroid;
    for (size_t a = 0; a < axes.size(); ++a) R.block<3, 1>(3 * v, 3 + a) = axes[a].cross(d);
  }
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(R);
  const Eigen::VectorXd diag = qr.matrixQR().topRows(r).diagonal().cwiseAbs();
  if (!(diag.minCoeff() > 1e-12 * diag.maxCoeff()))
    throw Error("rigid modes: the positions are collinear, the rotations are not independent");
  return qr.householderQ() * Eigen::MatrixXd::Identity(n, r);
}

Eigen::MatrixXd rigid_modes(const Eigen::VectorXd& x, bool rotations) {
  if (!rotations) return rigid_modes(x, std::vector<Eigen::Vector3d>{});
  return rigid_modes(
      x, {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()});
}

std::vector<Eigen::Vector3d> free_rotation_axes(const core::Energy& energy) {
  const std::vector<core::PointLoad>& loads = energy.loads();
  if (loads.empty())
    return {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
  // Dead loads all along one axis a leave the rotations about a free: f . (a x d) = 0.
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  for (const auto& l : loads)
    if (l.force.norm() > axis.norm()) axis = l.force;
  if (axis.norm() == 0)
    return {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
  axis.normalize();
  for (const auto& l : loads)
    if (l.force.cross(axis).norm() > 1e-12 * l.force.norm()) return {};
  return {axis};
}

Eigen::MatrixXd free_rigid_modes(const Problem& problem, const Eigen::VectorXd& x,
                                 RigidModes which) {
  const int n = problem.dimension();
  switch (which) {
    case RigidModes::automatic: {
      const auto* ep = dynamic_cast<const EnergyProblem*>(&problem);
      if (!ep)
        throw Error("stability: RigidModes::automatic needs an EnergyProblem; say which modes");
      return rigid_modes(x, free_rotation_axes(ep->energy()));
    }
    case RigidModes::none:
      return Eigen::MatrixXd(n, 0);
    case RigidModes::translations:
      return rigid_modes(x, false);
    case RigidModes::translations_and_rotations:
      return rigid_modes(x, true);
  }
  return Eigen::MatrixXd(n, 0);
}

Eigenpairs lowest_eigenpairs(const Problem& problem, const Eigen::VectorXd& x, int count,
                             const StabilityOptions& o) {
  const auto t_start = Clock::now();
  const int n = problem.dimension();
  if (x.size() != n)
    throw Error("stability: the configuration has " + std::to_string(x.size()) +
                " coordinates, the problem " + std::to_string(n));
  const auto* energy_problem = dynamic_cast<const EnergyProblem*>(&problem);
  const Eigen::MatrixXd Q = free_rigid_modes(problem, x, o.rigid);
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
  HessianFactor factor;
  const double mean_diag = [&] {
    const double m = H.sparse.diagonal().cwiseAbs().mean();
    return m > 0 ? m : 1.0;
  }();
  // Lower the shift until the factorization exists and the inertia puts sigma below the
  // (non-rigid) spectrum.
  double sigma = -o.initial_shift * mean_diag;
  bool below = false;
  for (int attempt = 0; attempt < o.max_shift_tries; ++attempt, sigma *= 10)
    if ((below = factor.factorize(H, -sigma, Q) && factor.negative_eigenvalues() == 0)) break;
  if (!below)
    throw Error("stability: no shift down to " + format_number(sigma / 10, 3) +
                " pN/nm lies below the spectrum with a positive-definite S - sigma I (" +
                std::to_string(factor.factorizations()) + " factorizations)");
  out = lanczos_lowest(H, factor, Q, count, o);
  out.factorizations = factor.factorizations();
  out.wall_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  return out;
}

Eigenpairs lanczos_lowest(const core::Hessian& H, const HessianFactor& factor,
                          const Eigen::MatrixXd& Q, int count, const StabilityOptions& o) {
  const auto t_start = Clock::now();
  const int n = static_cast<int>(H.sparse.rows());
  const int r = static_cast<int>(Q.cols()), dim = n - r;
  const int ncv =
      o.ncv > 0 ? std::min(o.ncv, dim) : std::min(std::max(2 * count + 1, count + 20), dim);
  if (count < 1 || ncv <= count)
    throw Error("stability: " + std::to_string(count) + " eigenpairs with a Lanczos basis of " +
                std::to_string(ncv) + " asked in a space of dimension " + std::to_string(dim) +
                " (need 1 <= count < ncv <= dimension)");
  const double sigma = -factor.shift();
  Eigenpairs out;
  out.rigid_modes = r;
  out.shift = sigma;
  ShiftInvert op(factor);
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
                " restarts (shift " + format_number(sigma, 3) + " pN/nm, tolerance " +
                format_number(o.tolerance, 3) + "); try a larger ncv");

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
