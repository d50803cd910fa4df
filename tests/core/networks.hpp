#pragma once
// Helpers shared by the tests of the energy, its Hessian and the minimizers.
#include <random>

#include "mesh/surface.hpp"

namespace erythro::test_support {

inline double mean_link_length(const mesh::Surface& s) {
  double sum = 0;
  for (const auto& l : s.topology.links()) sum += (s.x.col(l[0]) - s.x.col(l[1])).norm();
  return sum / s.topology.num_links();
}

// x with every coordinate moved by a uniform random amount in [-amplitude, amplitude] (seeded).
inline mesh::Points perturbed(const mesh::Points& x, double amplitude, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-amplitude, amplitude);
  mesh::Points y = x;
  for (int i = 0; i < y.size(); ++i) y.data()[i] += u(rng);
  return y;
}

}  // namespace erythro::test_support
