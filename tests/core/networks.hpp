#pragma once
// Helpers shared by the tests of the energy, its Hessian and the minimizers.
#include <random>

#include "core/parameters.hpp"
#include "mesh/generators.hpp"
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

// A small closed network for the solvers: the level-3 icosphere of radius 1 um decimated to
// 150 junctions (seeded), with the paper's tweezers parameters coarse-grained to its mean link
// length so that its moduli are the paper's.
struct SmallNetwork {
  mesh::Surface s;
  core::Parameters p;
};
inline SmallNetwork small_network(uint64_t seed) {
  SmallNetwork n;
  n.s = mesh::decimate(mesh::icosphere(3, 1000.0), 150, seed);
  n.p = core::Parameters::tweezers().coarse_grained(mean_link_length(n.s));
  return n;
}

}  // namespace erythro::test_support
