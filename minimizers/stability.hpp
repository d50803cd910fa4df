#pragma once
// Stability of a configuration: the lowest eigenpairs of the exact Hessian of Eq. 1 once the
// rigid-body motions are taken out. An equilibrium shape is a strict local minimum when the
// lowest non-rigid eigenvalue is positive; a negative one names the direction (the eigenvector)
// along which the shape gives way, e.g. at the critical bending/shear ratio of Eq. 17 where the
// biconcave shape stops being a minimum.
//
// The energy is invariant under the three translations and, without external loads, the three
// rotations. Those rigid directions, orthonormalized at x (columns of Q, see rigid_modes()),
// are excluded by restricting H to their orthogonal complement: the result is the spectrum of
// P H P on range(P), P = I - Q Q^T. At an equilibrium without loads, H Q = 0, so these are
// eigenpairs of H itself; away from one, the rotations are not eigenvectors of H (H (A x) = A g
// for the generator A of a rotation) and H v - lambda v keeps the component of H v along them.
//
// Algorithm: Lanczos with shift-invert (Spectra::SymEigsShiftSolver) around a shift sigma below
// the lowest non-rigid eigenvalue. Each Lanczos step applies
//   op(b) = P (P H P - sigma I)^-1 P b   on range(P)
// by the bordered solve y = B^-1 b - B^-1 Q (Q^T B^-1 Q)^-1 Q^T B^-1 b, B = H - sigma I, with B^-1
// through a CHOLMOD supernodal LL^T of K = S - sigma I and the Sherman-Morrison-Woodbury formula
// for the low-rank part U C U^T. Since S annihilates translations, LL^T needs sigma < 0; the first
// try is sigma = -initial_shift * mean|diag S|, lowered x10 while CHOLMOD reports K not positive
// definite or while the inertia (Sylvester's law through the Woodbury and bordered Schur
// complements, small dense matrices) says that P H P - sigma I has a negative eigenvalue on
// range(P), i.e. that sigma is not below the spectrum. The converged Lanczos vectors are then
// re-orthonormalized and a Rayleigh-Ritz step on their span gives the returned pairs (values:
// Rayleigh quotients v^T H v).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "minimizers/problem.hpp"

namespace erythro::minimizers {

// Rigid-body motions excluded from the spectrum.
enum class RigidModes {
  // For an EnergyProblem: translations, and rotations too if the energy has no loads (dead loads
  // are not rotation-invariant). Any other Problem must say which.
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
  int rigid_modes = 0;            // how many were excluded: 0, 3 or 6
  double rigid_overlap = 0;       // largest ||Q^T v|| over the returned vectors (~1e-15)
  double shift = 0;               // sigma, pN/nm
  int factorizations = 0;         // CHOLMOD numeric factorizations (one per shift tried)
  int iterations = 0;             // Lanczos restarts
  int operations = 0;             // applications of the shift-inverted operator (solves)
  double wall_s = 0;              // the whole call, Hessian assembly included
};

// The orthonormal rigid-body basis at x (3N): 3 translations, then (with `rotations`) the 3
// rotations about the centroid; 3N x 3 or 3N x 6.
Eigen::MatrixXd rigid_modes(const Eigen::VectorXd& x, bool rotations);

// The `count` lowest eigenpairs of the exact Hessian of `problem` at x, the rigid modes excluded
// (see above). Throws erythro::Error if x is outside the domain, count is out of range, no shift
// makes the factorization exist, or Lanczos does not converge.
Eigenpairs lowest_eigenpairs(const Problem& problem, const Eigen::VectorXd& x, int count,
                             const StabilityOptions& options = {});

}  // namespace erythro::minimizers
