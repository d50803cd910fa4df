#pragma once
// Small closed meshes for the mesh tests, built by hand so that these tests depend on nothing
// but mesh/surface (the generators are tested on their own). All are outward-oriented.
#include <gtest/gtest.h>

#include <array>
#include <string>
#include <vector>

#include "base/error.hpp"
#include "mesh/io.hpp"

namespace erythro::mesh::testing {

// The message of the erythro::Error that `f` throws (a test failure if it throws none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an erythro::Error";
  return "";
}

// Vertices 0 = origin, 1..3 = unit axis points: volume 1/6, area 3/2 + sqrt(3)/2.
inline FaceList tetrahedron() {
  FaceList m;
  m.x.resize(3, 4);
  m.x << 0, 1, 0, 0,  //
      0, 0, 1, 0,     //
      0, 0, 0, 1;
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return m;
}

// Vertices +-x (0, 1), +-y (2, 3), +-z (4, 5) at distance `r`; one triangle per octant.
inline FaceList octahedron(double r = 1.0) {
  FaceList m;
  m.x.resize(3, 6);
  m.x.setZero();
  for (int k = 0; k < 3; ++k) {
    m.x(k, 2 * k) = r;
    m.x(k, 2 * k + 1) = -r;
  }
  for (int s = 0; s < 8; ++s) {
    const int sx = s & 1, sy = (s >> 1) & 1, sz = (s >> 2) & 1;  // 1 = negative side
    const int X = sx, Y = 2 + sy, Z = 4 + sz;
    // (+x, +y, +z) is counter-clockwise from outside; each mirror reverses the orientation.
    if ((sx + sy + sz) % 2 == 0)
      m.triangles.push_back({X, Y, Z});
    else
      m.triangles.push_back({X, Z, Y});
  }
  return m;
}

// Unit cube [0,1]^3, vertex i at (i&1, (i>>1)&1, (i>>2)&1), two triangles per side:
// area 6 and volume 1, exactly in floating point.
inline FaceList cube() {
  FaceList m;
  m.x.resize(3, 8);
  for (int i = 0; i < 8; ++i) m.x.col(i) << (i & 1), (i >> 1) & 1, (i >> 2) & 1;
  const std::array<std::array<int, 4>, 6> quads = {
      {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}}};
  for (const auto& q : quads) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  return m;
}

// An octahedron whose coordinates are arbitrary doubles (no short decimal form), to check
// that files round-trip bit for bit.
inline FaceList awkward_octahedron() {
  FaceList m = octahedron(4000.0 / 3.0);
  for (int v = 0; v < 6; ++v)
    for (int k = 0; k < 3; ++k) m.x(k, v) += 1e-3 * (v + 1) / (k + 7.0) + 1e-12 / 3.0;
  return m;
}

}  // namespace erythro::mesh::testing
