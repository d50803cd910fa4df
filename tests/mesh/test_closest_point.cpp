// Tests of closest-point queries on a triangle mesh (mesh/closest_point, CGAL AABB tree): against
// exact answers on a cube, against the sphere an icosphere approximates, and against a brute-force
// search over all triangles.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>
#include <thread>

#include "mesh/closest_point.hpp"
#include "mesh/generators.hpp"
#include "meshes.hpp"

namespace erythro::mesh {
namespace {

constexpr double kR = 3270.0;  // nm

// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5): the
// independent reference for the tree.
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

double brute_force_distance(const Surface& s, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& f : s.topology.triangles())
    best = std::min(
        best, (p - closest_on_triangle(p, s.x.col(f[0]), s.x.col(f[1]), s.x.col(f[2]))).norm());
  return best;
}

std::vector<Eigen::Vector3d> random_directions(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  std::vector<Eigen::Vector3d> u(n);
  for (auto& d : u) d = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
  return u;
}

TEST(ClosestPoint, CubeExact) {
  const FaceList c = testing::cube();
  const Surface s = make_surface(c.x, c.triangles, "cube");
  const TriangleMeshSurface m(s);
  EXPECT_EQ(m.num_triangles(), 12);
  // Outside above the top face, inside just below it, and beyond a corner.
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0.3, 0.6, 2.0), Eigen::Vector3d(0.3, 0.6, 0.9)}) {
    const auto hit = m.closest(p);
    EXPECT_NEAR((hit.point - Eigen::Vector3d(0.3, 0.6, 1.0)).norm(), 0, 1e-15);
    EXPECT_NEAR((hit.normal - Eigen::Vector3d(0, 0, 1)).norm(), 0, 1e-15);
    const auto& f = s.topology.triangles()[hit.triangle];
    for (int v : f) EXPECT_EQ(s.x(2, v), 1.0);  // a triangle of the top face
  }
  EXPECT_NEAR((m.closest({2, 3, -1}).point - Eigen::Vector3d(1, 1, 0)).norm(), 0, 1e-15);
}

TEST(ClosestPoint, IcosphereOutsidePoints) {
  const Surface ico = icosphere(4, kR);
  const TriangleMeshSurface m(ico);
  // Chord error: how far inside the sphere the flat triangles reach (at their centroids'
  // directions, the least distance of a face plane from the centre).
  double inner = kR;
  for (const auto& f : ico.topology.triangles()) {
    const Eigen::Vector3d a = ico.x.col(f[0]), b = ico.x.col(f[1]), c = ico.x.col(f[2]);
    inner = std::min(inner, a.dot((b - a).cross(c - a).normalized()));
  }
  const double chord = kR - inner;
  ASSERT_GT(chord, 0);
  ASSERT_LT(chord, 2e-3 * kR);
  double max_link = 0;
  for (const auto& l : ico.topology.links())
    max_link = std::max(max_link, (ico.x.col(l[0]) - ico.x.col(l[1])).norm());
  int checked = 0;
  for (const auto& u : random_directions(500, 3)) {
    const Eigen::Vector3d p = 1.1 * kR * u;
    const auto hit = m.closest(p);
    const double dist = (p - hit.point).norm();
    // The mesh lies between the spheres of radius R - chord and R, so the closest point is
    // between 0.1 R and 0.1 R + chord away, and close to the radial projection R u.
    EXPECT_GE(dist, 0.1 * kR * (1 - 1e-12));
    EXPECT_LE(dist, 0.1 * kR + chord);
    EXPECT_GE(hit.point.norm(), kR - chord * (1 + 1e-9));
    // Off the ray by at most chord + 0.1 R sin(theta), theta the tilt of the face hit against u
    // (less than a link length over R).
    EXPECT_LE((hit.point - kR * u).norm(), chord + 0.1 * kR * max_link / kR);
    EXPECT_GT(hit.normal.dot(u), 0.99);
    EXPECT_NEAR(hit.normal.norm(), 1.0, 1e-12);
    if (checked++ < 100) {
      EXPECT_NEAR(dist, brute_force_distance(ico, p), 1e-9 * kR);
    }
  }
}

TEST(ClosestPoint, PointsOnTheMesh) {
  const Surface ico = icosphere(4, kR);
  const TriangleMeshSurface m(ico);
  for (Eigen::Index v = 0; v < ico.x.cols(); v += 37)
    EXPECT_LT((m.closest(ico.x.col(v)).point - ico.x.col(v)).norm(), 1e-9 * kR);
  // A point well inside triangle t is nearest to t alone.
  for (int t = 0; t < ico.topology.num_triangles(); t += 53) {
    const auto& f = ico.topology.triangles()[t];
    const Eigen::Vector3d p = 0.2 * ico.x.col(f[0]) + 0.3 * ico.x.col(f[1]) + 0.5 * ico.x.col(f[2]);
    const auto hit = m.closest(p);
    EXPECT_LT((hit.point - p).norm(), 1e-9 * kR);
    EXPECT_EQ(hit.triangle, t);
  }
}

TEST(ClosestPoint, InsidePointsAndBiconcave) {
  // Inside a biconcave cell, against brute force (the dimple makes the closest point differ from
  // the radial projection).
  const Surface cell = project_onto(icosphere(3, 1.0), Eq14Surface::biconcave());
  const TriangleMeshSurface m(cell);
  for (const auto& u : random_directions(100, 4)) {
    const Eigen::Vector3d p = 0.7 * Eq14Surface::biconcave().project_radially(u);
    const auto hit = m.closest(p);
    EXPECT_NEAR((p - hit.point).norm(), brute_force_distance(cell, p), 1e-9 * kR);
  }
}

TEST(ClosestPoint, ConcurrentQueriesAndMove) {
  const Surface ico = icosphere(3, kR);
  TriangleMeshSurface m(ico);
  const auto dirs = random_directions(2000, 5);
  std::vector<TriangleMeshSurface::Hit> serial;
  for (const auto& u : dirs) serial.push_back(m.closest(1.05 * kR * u));
  std::vector<TriangleMeshSurface::Hit> a(dirs.size()), b(dirs.size());
  std::thread t1([&] {
    for (size_t i = 0; i < dirs.size(); ++i) a[i] = m.closest(1.05 * kR * dirs[i]);
  });
  std::thread t2([&] {
    for (size_t i = dirs.size(); i-- > 0;) b[i] = m.closest(1.05 * kR * dirs[i]);
  });
  t1.join();
  t2.join();
  for (size_t i = 0; i < dirs.size(); ++i) {
    ASSERT_EQ(a[i].point, serial[i].point);
    ASSERT_EQ(b[i].point, serial[i].point);
    ASSERT_EQ(a[i].triangle, serial[i].triangle);
  }
  // Moving keeps the tree valid (its triangles live behind the pointer).
  TriangleMeshSurface moved(std::move(m));
  EXPECT_EQ(moved.closest(1.05 * kR * dirs[0]).point, serial[0].point);
}

TEST(ClosestPoint, BadInput) {
  const Surface ico = icosphere(1, kR);
  const TriangleMeshSurface m(ico);
  EXPECT_THROW(m.closest({std::nan(""), 0, 0}), Error);
  Surface bad = ico;
  bad.x = bad.x.leftCols(5).eval();
  EXPECT_THROW(TriangleMeshSurface{bad}, Error);
}

}  // namespace
}  // namespace erythro::mesh
