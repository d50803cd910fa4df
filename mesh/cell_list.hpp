#pragma once
// Neighbour search for points in 3-D by a uniform grid of cells at least `cutoff` wide: every
// pair closer than the cutoff is found by looking at a point's own cell and its 26 neighbours,
// in O(N) for points spread over a surface. Used by the liquid network generator (pair forces,
// Verlet lists) and by the R_C link rule of the network statistics.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "base/error.hpp"
#include "mesh/surface.hpp"

namespace erythro::mesh {

class CellList {
 public:
  // Bins the columns of x (nm) into cells of side >= cutoff (nm, > 0).
  CellList(const Points& x, double cutoff) : cutoff_(cutoff) {
    if (!(cutoff > 0)) throw Error("cell list: the cutoff must be positive");
    const int n = static_cast<int>(x.cols());
    if (n == 0) return;
    lo_ = x.rowwise().minCoeff();
    const Eigen::Vector3d span = x.rowwise().maxCoeff() - lo_;
    // At most ~n cells in all (a surface fills a thin shell of the box): coarser cells then.
    double side = cutoff;
    const double cells = ((span / side).array().floor().cwiseMax(0) + 1).prod();
    if (cells > 8.0 * n + 64) side *= std::cbrt(cells / (8.0 * n + 64));
    side_ = side;
    for (int k = 0; k < 3; ++k) dims_[k] = static_cast<int>(std::floor(span[k] / side)) + 1;
    start_.assign(static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2] + 1, 0);
    cell_of_.resize(n);
    for (int i = 0; i < n; ++i) {
      cell_of_[i] = cell_index(x.col(i));
      ++start_[cell_of_[i] + 1];
    }
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    order_.resize(n);
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (int i = 0; i < n; ++i) order_[fill[cell_of_[i]]++] = i;
  }

  // Calls f(i, j, r2) once for every pair i < j with |x_i - x_j|^2 < cutoff^2. `x` must be the
  // points the list was built from (or points moved by less than the slack the caller allows).
  template <class F>
  void for_each_pair(const Points& x, F&& f) const {
    const double rc2 = cutoff_ * cutoff_;
    const int n = static_cast<int>(order_.size());
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d xi = x.col(i);
      for_each_neighbour_cell(cell_of_[i], [&](int c) {
        for (int s = start_[c]; s < start_[c + 1]; ++s) {
          const int j = order_[s];
          if (j <= i) continue;
          const double r2 = (x.col(j) - xi).squaredNorm();
          if (r2 < rc2) f(i, j, r2);
        }
      });
    }
  }

  // All pairs i < j closer than the cutoff, sorted.
  std::vector<Link> pairs(const Points& x) const {
    std::vector<Link> out;
    for_each_pair(x, [&](int i, int j, double) { out.push_back({i, j}); });
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  int cell_index(const Eigen::Vector3d& p) const {
    std::array<int, 3> c;
    for (int k = 0; k < 3; ++k)
      c[k] = std::clamp(static_cast<int>(std::floor((p[k] - lo_[k]) / side_)), 0, dims_[k] - 1);
    return (c[0] * dims_[1] + c[1]) * dims_[2] + c[2];
  }
  template <class G>
  void for_each_neighbour_cell(int cell, G&& g) const {
    const int cz = cell % dims_[2], cy = (cell / dims_[2]) % dims_[1],
              cx = cell / (dims_[2] * dims_[1]);
    for (int ax = std::max(cx - 1, 0); ax <= std::min(cx + 1, dims_[0] - 1); ++ax)
      for (int ay = std::max(cy - 1, 0); ay <= std::min(cy + 1, dims_[1] - 1); ++ay)
        for (int az = std::max(cz - 1, 0); az <= std::min(cz + 1, dims_[2] - 1); ++az)
          g((ax * dims_[1] + ay) * dims_[2] + az);
  }

  double cutoff_;
  double side_ = 1;
  Eigen::Vector3d lo_ = Eigen::Vector3d::Zero();
  std::array<int, 3> dims_{1, 1, 1};
  std::vector<int> start_;    // cell c holds order_[start_[c] .. start_[c+1])
  std::vector<int> order_;    // point indices sorted by cell
  std::vector<int> cell_of_;  // cell of each point
};

}  // namespace erythro::mesh
