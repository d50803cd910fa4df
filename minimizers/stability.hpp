#pragma once
// Stability of a configuration: the lowest eigenpairs of the exact Hessian of Eq. 1 once the
// rigid-body motions are taken out. An equilibrium shape is a strict local minimum when the
// lowest non-rigid eigenvalue is positive; a negative one names the direction (the eigenvector)
// along which the shape gives way, e.g. at the critical bending/shear ratio of Eq. 17 where the
// biconcave shape stops being a minimum.
//
// The energy is invariant under the three translations and, without external loads, the three
// rotations; dead loads all along one axis (the tweezers' x) leave the rotation about that axis
// free too (free_rotation_axes()). Those rigid directions, orthonormalized at x (columns of Q,
// see rigid_modes()),
// are excluded by restricting H to their orthogonal complement: the result is the spectrum of
// P H P on range(P), P = I - Q Q^T. At an equilibrium without loads, H Q = 0, so these are
// eigenpairs of H itself; away from one, the rotations are not eigenvectors of H (H (A x) = A g
// for the generator A of a rotation) and H v - lambda v keeps the component of H v along them.
//
// Algorithm: Lanczos with shift-invert (Spectra::SymEigsShiftSolver) around a shift sigma below
// the lowest non-rigid eigenvalue. Each Lanczos step applies
//   op(b) = P (P H P - sigma I)^-1 P b   on range(P)
// through a HessianFactor of H - sigma I (minimizers/hessian_factor.hpp: CHOLMOD for the sparse
// part, Woodbury for the low-rank part, the rigid modes bordered out). Since S annihilates
// translations, LL^T needs sigma < 0; the first try is sigma = -initial_shift * mean|diag S|,
// lowered x10 while CHOLMOD reports S - sigma I not positive definite or while the inertia says
// that P H P - sigma I has a negative eigenvalue on range(P), i.e. that sigma is not below the
// spectrum. The converged Lanczos vectors are then
// re-orthonormalized and a Rayleigh-Ritz step on their span gives the returned pairs (values:
// Rayleigh quotients v^T H v).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "minimizers/hessian_factor.hpp"
#include "minimizers/problem.hpp"

namespace erythro::minimizers {

// Rigid-body motions excluded from the spectrum.
enum class RigidModes {
  // For an EnergyProblem: translations, and the rotations free_rotation_axes() names (all three
  // without loads; about the load axis when every dead load is along one axis; none otherwise).
  // Any other Problem must say which.
  automatic,
  none,
  translations,
  translations_and_rotations,
};

struct StabilityOptions {
  RigidModes rigid = RigidModes::automatic;
  // First shift: sigma = -initial_shift * mean |diag S| (pN/nm); lowered x10 up to max_shift_tries
  // times. Shift-invert converges fastest for sigma just below the lowest eigenvalue; a stable
  // shape needs no retry.
  double initial_shift = 1e-8;
  int max_shift_tries = 16;
  // Lanczos basis size; 0: min(max(2 count + 1, count + 20), dimension of range(P)).
  int ncv = 0;
  int max_restarts = 1000;
  // Spectra's tolerance, relative to each eigenvalue of the shift-inverted operator.
  double tolerance = 1e-10;
  uint64_t seed = 1;  // of the Lanczos start vector
};

struct Eigenpairs {
  Eigen::VectorXd values;         // ascending, pN/nm
  Eigen::MatrixXd vectors;        // 3N x count, orthonormal, orthogonal to the rigid modes
  std::vector<double> residuals;  // ||H v - lambda v|| with the full exact Hessian, pN/nm
  int rigid_modes = 0;            // how many were excluded: 0, 3, 4 or 6
  double rigid_overlap = 0;       // largest ||Q^T v|| over the returned vectors (~1e-15)
  double shift = 0;               // sigma, pN/nm
  int factorizations = 0;         // CHOLMOD numeric factorizations (one per shift tried)
  int iterations = 0;             // Lanczos restarts
  int operations = 0;             // applications of the shift-inverted operator (solves)
  double wall_s = 0;              // the whole call, Hessian assembly included
};

// The orthonormal rigid-body basis at x (3N): 3 translations, then the rotations about the
// centroid around `axes`; 3N x (3 + axes). With `rotations`, all three axes.
Eigen::MatrixXd rigid_modes(const Eigen::VectorXd& x, const std::vector<Eigen::Vector3d>& axes);
Eigen::MatrixXd rigid_modes(const Eigen::VectorXd& x, bool rotations);

// The axes about which the energy is rotation-invariant: x, y and z without loads; the common
// axis of the dead loads if they are all parallel (a rotation about it leaves every load's
// work f . x unchanged, so the tweezers' rotation about x is free); none otherwise.
std::vector<Eigen::Vector3d> free_rotation_axes(const core::Energy& energy);

// The rigid modes `which` names for `problem` at x (automatic: free_rotation_axes()).
Eigen::MatrixXd free_rigid_modes(const Problem& problem, const Eigen::VectorXd& x,
                                 RigidModes which);

// The `count` lowest eigenpairs of the exact Hessian of `problem` at x, the rigid modes excluded
// (see above). Throws erythro::Error if x is outside the domain, count is out of range, no shift
// makes the factorization exist, or Lanczos does not converge.
Eigenpairs lowest_eigenpairs(const Problem& problem, const Eigen::VectorXd& x, int count,
                             const StabilityOptions& options = {});

// The Lanczos part of the above, with a factor in hand: the `count` lowest eigenpairs of P H P
// on range(P) by shift-invert around sigma = -factor.shift(), `factor` a HessianFactor of H with
// the rigid modes Q. The caller has checked (factor.negative_eigenvalues() == 0) that sigma is
// below the spectrum, so the eigenvalues nearest to it are the lowest. Throws erythro::Error if
// Lanczos does not converge.
Eigenpairs lanczos_lowest(const core::Hessian& H, const HessianFactor& factor,
                          const Eigen::MatrixXd& Q, int count, const StabilityOptions& options);

}  // namespace erythro::minimizers
