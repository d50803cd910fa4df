#pragma once
// The Hessian of Eq. 1 for the Newton solver, H = S + U C U^T: a sparse part S of 3x3 blocks,
// one per junction and one per pair of junctions coupled by a link or a hinge, and a dense
// low-rank part from the global terms (total area, Eq. 3; volume, Eq. 2; the Eq. 15
// normalization), kept as its factors U (3N x k) and C (k x k) and never formed.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "mesh/surface.hpp"

namespace erythro::core {

enum class HessianKind {
  // The second derivative of Eq. 1 itself.
  exact,
  // A positive semi-definite approximation for far from a minimum: of each element only the
  // part that is PSD by construction (Gauss-Newton parts of the plaquette and hinge terms, the
  // link's transverse stiffness V'/L clamped at 0, the Eq. 15 low-rank part projected), which
  // makes every Newton direction a descent direction.
  convex,
};

struct Hessian {
  // Upper triangle of S, 3N x 3N, coordinates ordered (x0, y0, z0, x1, ...). Its pattern is
  // the same for every configuration of a topology.
  Eigen::SparseMatrix<double> sparse;
  Eigen::MatrixXd U;  // 3N x k
  Eigen::MatrixXd C;  // k x k, symmetric
  // H v, with the low-rank part applied through its factors.
  Eigen::VectorXd apply(const Eigen::VectorXd& v) const;
  // The full matrix, for tests on small networks.
  Eigen::MatrixXd dense() const;
};

// Where each 3x3 block of S lives in its column-major upper-triangle storage.
class HessianPattern {
 public:
  explicit HessianPattern(const mesh::Topology& topology);
  // A sparse matrix with this pattern and zero values.
  Eigen::SparseMatrix<double> matrix() const;
  // Entry (r, s) of block (u, v), u <= v (r <= s if u == v), is at column(v, s) +
  // block_offset(u, v) + r in the value array: where column 3v + s starts, and where the block
  // starts within each of its columns (the search for u, done once per block).
  int column(int v, int s) const { return col_ptr_[3 * v + s]; }
  int block_offset(int u, int v) const { return 3 * rank(u, v); }

 private:
  // Position of u among the pattern neighbours of v that are <= v (v itself is the last).
  int rank(int u, int v) const {
    int k = lower_start_[v];
    while (lower_[k] != u) ++k;
    return k - lower_start_[v];
  }
  std::vector<int> lower_start_, lower_;  // per junction: sorted neighbours u <= v
  std::vector<int> col_ptr_, rows_;
};

}  // namespace erythro::core
