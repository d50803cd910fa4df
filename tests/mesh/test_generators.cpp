// Tests of the network generators: icosahedron subdivision, Eq. 14 surfaces, radial projection,
// Delaunay retriangulation on the sphere and the paper's random decimation (40,962 -> 28,673).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <iostream>
#include <numbers>
#include <random>

#include "mesh/generators.hpp"

namespace erythro::mesh {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kUm2 = 1e6;  // nm^2 per um^2
constexpr double kUm3 = 1e9;  // nm^3 per um^3

// Residual of the implicit form of Eq. 14, y^2 - R^2 (1 - rho^2) P(rho^2)^2, relative to R^2.
double eq14_residual(const Eq14Surface& s, const Eigen::Vector3d& q) {
  const double rho2 = (q.x() * q.x() + q.z() * q.z()) / (s.R * s.R);
  const double P = s.c0 + s.c1 * rho2 + s.c2 * rho2 * rho2;
  return (q.y() * q.y() - s.R * s.R * (1 - rho2) * P * P) / (s.R * s.R);
}

// ---------------------------------------------------------------------------------------------
// Icosphere

TEST(Icosphere, CountsPerLevel) {
  for (int level = 0; level <= 6; ++level) {
    const Surface s = icosphere(level, 1.0);
    const int v = 10 * (1 << (2 * level)) + 2;
    EXPECT_EQ(s.topology.num_vertices(), v) << "level " << level;
    EXPECT_EQ(s.topology.num_triangles(), 2 * v - 4) << "level " << level;
    EXPECT_EQ(s.topology.num_links(), 3 * v - 6) << "level " << level;
    EXPECT_EQ(s.topology.euler_characteristic(), 2);
  }
}

// Speed is measured by bench/, not asserted here.
TEST(Icosphere, Level6IsThePaperNetwork) {
  const Surface s = icosphere(6, 3270.0);
  EXPECT_EQ(s.topology.num_vertices(), 40962);
  // Only the 12 icosahedron corners are degree 5 (the disclinations the paper blames for shape
  // artifacts); every other vertex is degree 6.
  int deg5 = 0, deg6 = 0;
  for (int d : s.topology.degree()) (d == 5 ? deg5 : deg6) += (d == 5 || d == 6);
  EXPECT_EQ(deg5, 12);
  EXPECT_EQ(deg6, 40962 - 12);
}

TEST(Icosphere, VerticesOnTheSphere) {
  const double R = 3270.0;
  for (int level : {0, 3, 6}) {
    const Surface s = icosphere(level, R);
    for (Eigen::Index v = 0; v < s.x.cols(); ++v)
      ASSERT_NEAR(s.x.col(v).norm() / R, 1.0, 1e-12) << "level " << level << " vertex " << v;
  }
}

TEST(Icosphere, AreaAndVolumeConvergeSecondOrder) {
  const double R = 3270.0, A = 4 * kPi * R * R, V = 4.0 / 3.0 * kPi * R * R * R;
  double prev_a = 0, prev_v = 0;
  for (int level = 0; level <= 6; ++level) {
    const Surface s = icosphere(level, R);
    // Inscribed polyhedron: both are below the sphere's values.
    const double ea = (A - total_area(s.topology, s.x)) / A;
    const double ev = (V - enclosed_volume(s.topology, s.x)) / V;
    EXPECT_GT(ea, 0);
    EXPECT_GT(ev, 0);
    if (level >= 2) {  // asymptotic regime: halving the link length quarters the error
      EXPECT_NEAR(prev_a / ea, 4.0, 0.3) << "level " << level;
      EXPECT_NEAR(prev_v / ev, 4.0, 0.3) << "level " << level;
    }
    prev_a = ea;
    prev_v = ev;
  }
  EXPECT_LT(prev_a, 1e-3);  // level 6
  EXPECT_LT(prev_v, 1e-3);
}

TEST(Icosphere, OutwardOriented) {
  const Surface s = icosphere(2, 1.0);
  for (const auto& f : s.topology.triangles()) {
    const Eigen::Vector3d a = s.x.col(f[0]), b = s.x.col(f[1]), c = s.x.col(f[2]);
    EXPECT_GT((b - a).cross(c - a).dot(a + b + c), 0);
  }
}

TEST(Icosphere, BadArguments) {
  for (int level : {-1, 10}) {
    try {
      icosphere(level, 1.0);
      FAIL() << "level " << level << " accepted";
    } catch (const Error& e) {
      EXPECT_NE(
          std::string(e.what()).find("icosphere level " + std::to_string(level) + " out of range"),
          std::string::npos)
          << e.what();
    }
  }
  EXPECT_THROW(icosphere(2, 0.0), Error);
  EXPECT_THROW(icosphere(2, -1.0), Error);
  EXPECT_THROW(icosphere(2, std::nan("")), Error);
}

// ---------------------------------------------------------------------------------------------
// Eq. 14

TEST(Eq14, ParameterSets) {
  const Eq14Surface s = Eq14Surface::sphere(), b = Eq14Surface::biconcave();
  EXPECT_EQ(s.R, 3270.0);
  EXPECT_EQ(s.c0, 1.0);
  EXPECT_EQ(b.R, 3910.0);
  EXPECT_EQ(b.c2, -0.561381);
  // The morph ends are exactly the two parameter sets.
  const Eq14Surface m0 = Eq14Surface::morph(0), m1 = Eq14Surface::morph(1);
  EXPECT_EQ(m0.R, s.R);
  EXPECT_EQ(m0.c0, s.c0);
  EXPECT_EQ(m0.c1, s.c1);
  EXPECT_EQ(m0.c2, s.c2);
  EXPECT_EQ(m1.R, b.R);
  EXPECT_EQ(m1.c0, b.c0);
  EXPECT_EQ(m1.c1, b.c1);
  EXPECT_EQ(m1.c2, b.c2);
  const Eq14Surface h = Eq14Surface::morph(0.5);
  EXPECT_DOUBLE_EQ(h.R, 3590.0);
  EXPECT_DOUBLE_EQ(h.c1, 0.5 * 1.001279);
}

TEST(Eq14, MorphOutOfRange) {
  EXPECT_THROW(Eq14Surface::morph(-1e-9), Error);
  EXPECT_THROW(Eq14Surface::morph(1.0 + 1e-9), Error);
  EXPECT_THROW(Eq14Surface::morph(std::nan("")), Error);
}

TEST(Eq14, SphereAreaVolumeAnalytic) {
  const Eq14Surface s = Eq14Surface::sphere();
  const double R = 3270.0;
  EXPECT_NEAR(s.area() / (4 * kPi * R * R), 1.0, 1e-12);
  EXPECT_NEAR(s.volume() / (4.0 / 3.0 * kPi * R * R * R), 1.0, 1e-12);
  // The same closed form as for the biconcave volume below, with c = (1, 0, 0).
  EXPECT_NEAR(s.volume() / (2 * kPi * std::pow(R, 3) * 2.0 / 3), 1.0, 1e-12);
  EXPECT_NEAR(s.area() / kUm2, 134.37, 0.005);
  EXPECT_NEAR(s.volume() / kUm3, 146.46, 0.005);
}

TEST(Eq14, BiconcaveAreaVolumeThickness) {
  const Eq14Surface b = Eq14Surface::biconcave();
  EXPECT_NEAR(b.area() / kUm2, 134.09, 0.005);
  // Reference by an independent quadrature (mpmath tanh-sinh in r, 30 digits).
  EXPECT_NEAR(b.area() / (134.089701713383683 * kUm2), 1.0, 1e-12);
  // Closed form: with x = rho^2, V = 2 pi R^3 int_0^1 sqrt(1-x) (c0 + c1 x + c2 x^2) dx
  //   = 2 pi R^3 (2/3 c0 + 4/15 c1 + 16/105 c2) = 94.0911 um^3 (quoted as 94.1 um^3).
  const double v_exact =
      2 * kPi * std::pow(b.R, 3) * (2.0 / 3 * b.c0 + 4.0 / 15 * b.c1 + 16.0 / 105 * b.c2);
  EXPECT_NEAR(b.volume() / v_exact, 1.0, 1e-12);
  EXPECT_NEAR(b.volume() / kUm3, 94.1, 0.01);
  EXPECT_DOUBLE_EQ(b.half_thickness(0), b.R * b.c0);
  EXPECT_NEAR(2 * b.half_thickness(0) / 1e3, 0.810, 0.0005);
  EXPECT_EQ(b.half_thickness(b.R), 0.0);
  // Maximum full thickness 2.566 um at r = 2.74 um (golden-section search on [1, 3.9] um).
  double lo = 1000, hi = 3900;
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int it = 0; it < 100; ++it) {
    const double m1 = hi - g * (hi - lo), m2 = lo + g * (hi - lo);
    if (b.half_thickness(m1) > b.half_thickness(m2))
      hi = m2;
    else
      lo = m1;
  }
  EXPECT_NEAR(lo / 1e3, 2.74, 0.005);
  EXPECT_NEAR(2 * b.half_thickness(lo) / 1e3, 2.566, 0.0005);
}

TEST(Eq14, QuadratureConvergedForMorph) {
  // Area and volume are smooth in t; a coarse check that neither quadrature is erratic.
  double prev_v = Eq14Surface::morph(0).volume();
  for (double t = 0.1; t <= 1.0 + 1e-12; t += 0.1) {
    const Eq14Surface m = Eq14Surface::morph(std::min(t, 1.0));
    const double v = m.volume();
    EXPECT_LT(v, prev_v) << "t " << t;  // the sphere deflates monotonically into the discocyte
    EXPECT_GT(m.area(), 0);
    prev_v = v;
  }
}

TEST(Eq14, HalfThicknessRange) {
  const Eq14Surface s = Eq14Surface::sphere();
  EXPECT_DOUBLE_EQ(s.half_thickness(0), 3270.0);
  EXPECT_NEAR(s.half_thickness(0.6 * 3270.0), 0.8 * 3270.0, 1e-9);
  EXPECT_THROW(s.half_thickness(-1), Error);
  EXPECT_THROW(s.half_thickness(3271), Error);
}

// Every surface of the morph must be star-shaped about the origin (the projection's premise):
// along the meridian the polar angle of the point must increase strictly.
TEST(Eq14, MorphSurfacesAreStarShaped) {
  for (double t : {0.0, 0.25, 0.5, 0.75, 1.0}) {
    const Eq14Surface m = Eq14Surface::morph(t);
    double prev = -1;
    for (int i = 0; i <= 20000; ++i) {
      const double r = m.R * i / 20000.0;
      const double angle = std::atan2(r, m.half_thickness(r));
      ASSERT_GT(angle, prev) << "t " << t << " r " << r;
      prev = angle;
    }
  }
}

TEST(Eq14, ProjectRadiallyLandsOnSurface) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;  // distribution output may vary: only test inputs
  std::vector<Eigen::Vector3d> dirs;
  for (int i = 0; i < 2000; ++i) dirs.emplace_back(normal(rng), normal(rng), normal(rng));
  // Poles, rim and their neighbourhoods.
  for (double e : {0.0, 1e-14, 1e-9, 1e-5, 1e-2}) {
    dirs.emplace_back(e, 1, 0);
    dirs.emplace_back(0, -1, e);
    dirs.emplace_back(e, -1, e);
    dirs.emplace_back(1, e, 0);
    dirs.emplace_back(0, -e, 1);
    dirs.emplace_back(-1, e, -1);
  }
  for (const Eq14Surface& s :
       {Eq14Surface::sphere(), Eq14Surface::biconcave(), Eq14Surface::morph(0.5)}) {
    double worst = 0;
    for (const auto& d : dirs) {
      for (double scale : {1e-3, 1.0, 1e4}) {
        const Eigen::Vector3d p = scale * d;
        const Eigen::Vector3d q = s.project_radially(p);
        worst = std::max(worst, std::abs(eq14_residual(s, q)));
        // On the ray through p, on the same side of the origin.
        ASSERT_LT(q.normalized().cross(p.normalized()).norm(), 1e-14);
        ASSERT_GT(q.dot(p), 0);
        ASSERT_LE(std::hypot(q.x(), q.z()), s.R * (1 + 1e-14));
      }
    }
    EXPECT_LT(worst, 1e-12) << "R " << s.R << " c0 " << s.c0;
  }
  // Exact special points.
  const Eq14Surface b = Eq14Surface::biconcave();
  EXPECT_NEAR(b.project_radially({0, 5, 0}).y(), b.R * b.c0, 1e-9);
  EXPECT_NEAR(b.project_radially({0, -5, 0}).y(), -b.R * b.c0, 1e-9);
  EXPECT_NEAR(b.project_radially({3, 0, 4}).norm(), b.R, 1e-9);
}

TEST(Eq14, ProjectRadiallyRejectsBadPoints) {
  const Eq14Surface s = Eq14Surface::biconcave();
  EXPECT_THROW(s.project_radially({0, 0, 0}), Error);
  EXPECT_THROW(s.project_radially({std::nan(""), 1, 0}), Error);
  EXPECT_THROW(s.project_radially({INFINITY, 1, 0}), Error);
}

TEST(Eq14, ProjectedIcosphereMatchesAnalytic) {
  const Surface ico = icosphere(5, 1000.0);
  for (const Eq14Surface& e : {Eq14Surface::biconcave(), Eq14Surface::morph(0.5)}) {
    const Surface s = project_onto(ico, e);
    EXPECT_EQ(s.topology.num_vertices(), ico.topology.num_vertices());
    EXPECT_EQ(s.topology.triangles(), ico.topology.triangles());
    const double a = total_area(s.topology, s.x), v = enclosed_volume(s.topology, s.x);
    EXPECT_NEAR(a / e.area(), 1.0, 0.01);
    EXPECT_NEAR(v / e.volume(), 1.0, 0.01);
    for (Eigen::Index i = 0; i < s.x.cols(); ++i)
      ASSERT_LT(std::abs(eq14_residual(e, s.x.col(i))), 1e-12);
  }
}

// ---------------------------------------------------------------------------------------------
// Triangulation of star-shaped points

TEST(Triangulate, IcospherePointsGiveClosedOutwardSurface) {
  const Surface ico = icosphere(3, 3270.0);
  const Surface s = triangulate_star_shaped(ico.x);
  EXPECT_EQ(s.topology.num_vertices(), ico.topology.num_vertices());
  EXPECT_EQ(s.topology.num_triangles(), 2 * s.topology.num_vertices() - 4);
  EXPECT_EQ(s.x, ico.x);
  for (const auto& f : s.topology.triangles())
    EXPECT_GT(
        s.x.col(f[0]).dot(Eigen::Vector3d(s.x.col(f[1])).cross(Eigen::Vector3d(s.x.col(f[2])))), 0);
  EXPECT_NEAR(total_area(s.topology, s.x), total_area(ico.topology, ico.x),
              1e-6 * total_area(ico.topology, ico.x));
}

TEST(Triangulate, BiconcaveProjectedPoints) {
  const Eq14Surface b = Eq14Surface::biconcave();
  const Surface p = project_onto(icosphere(4, 1.0), b);
  const Surface s = triangulate_star_shaped(p.x, "biconcave points");
  EXPECT_EQ(s.topology.num_vertices(), p.topology.num_vertices());
  EXPECT_EQ(s.x, p.x);  // original positions, not their projections onto the unit sphere
  EXPECT_NEAR(total_area(s.topology, s.x) / b.area(), 1.0, 0.02);
  EXPECT_NEAR(enclosed_volume(s.topology, s.x) / b.volume(), 1.0, 0.02);
}

TEST(Triangulate, Tetrahedron) {
  Points x(3, 4);
  x << 1, -1, -1, 1,  //
      1, -1, 1, -1,   //
      1, 1, -1, -1;
  const Surface s = triangulate_star_shaped(x);
  EXPECT_EQ(s.topology.num_triangles(), 4);
  EXPECT_GT(enclosed_volume(s.topology, s.x), 0);
}

TEST(Triangulate, BadInput) {
  Points three(3, 3);
  three << 1, 0, 0, 0, 1, 0, 0, 0, 1;
  EXPECT_THROW(triangulate_star_shaped(three), Error);

  // All on one great circle (the equator): dimension 1.
  Points ring(3, 8);
  for (int i = 0; i < 8; ++i) ring.col(i) << std::cos(i * kPi / 4), 0, std::sin(i * kPi / 4);
  try {
    triangulate_star_shaped(ring);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("great circle"), std::string::npos) << e.what();
  }

  // All in one hemisphere: the points do not surround the origin.
  Points cap = icosphere(2, 1.0).x;
  std::vector<int> upper;
  for (Eigen::Index i = 0; i < cap.cols(); ++i)
    if (cap(1, i) > 0.1) upper.push_back(static_cast<int>(i));
  Points half(3, upper.size());
  for (size_t i = 0; i < upper.size(); ++i) half.col(i) = cap.col(upper[i]);
  try {
    triangulate_star_shaped(half);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("surround the origin"), std::string::npos) << e.what();
  }

  // Two points with the same direction (different radii): CGAL would merge them.
  Points dup = icosphere(1, 1.0).x;
  dup.col(7) = 2.0 * dup.col(3);
  try {
    triangulate_star_shaped(dup);
    FAIL();
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("point 7"), std::string::npos) << m;
    EXPECT_NE(m.find("point 3"), std::string::npos) << m;
  }

  Points zero = icosphere(1, 1.0).x;
  zero.col(5).setZero();
  EXPECT_THROW(triangulate_star_shaped(zero), Error);
  zero.col(5) << std::nan(""), 0, 1;
  EXPECT_THROW(triangulate_star_shaped(zero), Error);
}

// ---------------------------------------------------------------------------------------------
// Decimation

// True if every column of `sub` equals a column of `full`, in the same relative order.
bool is_ordered_subset(const Points& sub, const Points& full) {
  Eigen::Index j = 0;
  for (Eigen::Index i = 0; i < sub.cols(); ++i) {
    while (j < full.cols() && full.col(j) != sub.col(i)) ++j;
    if (j == full.cols()) return false;
    ++j;
  }
  return true;
}

TEST(Decimate, PaperNetwork) {
  const Surface ico = icosphere(6, 3270.0);
  const Surface s = decimate(ico, 12289, 2005);
  EXPECT_EQ(s.topology.num_vertices(), 28673);
  EXPECT_EQ(s.topology.num_triangles(), 2 * 28673 - 4);
  EXPECT_EQ(s.topology.euler_characteristic(), 2);
  EXPECT_TRUE(is_ordered_subset(s.x, ico.x));
  const double R = 3270.0;
  EXPECT_NEAR(total_area(s.topology, s.x) / (4 * kPi * R * R), 1.0, 2e-3);

  // Reproducible: same seed, identical network; another seed, another network.
  const Surface again = decimate(ico, 12289, 2005);
  EXPECT_EQ(again.x, s.x);
  EXPECT_EQ(again.topology.triangles(), s.topology.triangles());
  const Surface other = decimate(ico, 12289, 2006);
  EXPECT_EQ(other.topology.num_vertices(), 28673);
  EXPECT_NE(other.x, s.x);
}

TEST(Decimate, UniformChoice) {
  // Each vertex is deleted with probability count/n; check frequencies over many seeds.
  const Surface ico = icosphere(2, 1.0);  // 162 vertices
  const int n = 162, count = 81, trials = 300;
  std::vector<int> kept(n, 0);
  for (int seed = 0; seed < trials; ++seed) {
    const Surface s = decimate(ico, count, seed);
    ASSERT_EQ(s.topology.num_vertices(), n - count);
    Eigen::Index j = 0;
    for (Eigen::Index i = 0; i < s.x.cols(); ++i) {
      while (ico.x.col(j) != s.x.col(i)) ++j;
      ++kept[j++];
    }
  }
  // Binomial(300, 1/2) per vertex: sd 8.7; 5 sd bounds.
  for (int v = 0; v < n; ++v) {
    EXPECT_GT(kept[v], 150 - 44) << "vertex " << v;
    EXPECT_LT(kept[v], 150 + 44) << "vertex " << v;
  }
}

TEST(Decimate, ZeroCountRetriangulates) {
  const Surface ico = icosphere(2, 1.0);
  const Surface s = decimate(ico, 0, 1);
  EXPECT_EQ(s.x, ico.x);
  EXPECT_EQ(s.topology.num_triangles(), ico.topology.num_triangles());
}

TEST(Decimate, BadCount) {
  const Surface ico = icosphere(1, 1.0);  // 42 vertices
  EXPECT_THROW(decimate(ico, -1, 1), Error);
  EXPECT_THROW(decimate(ico, 39, 1), Error);
  EXPECT_THROW(decimate(ico, 42, 1), Error);
  EXPECT_EQ(decimate(ico, 30, 1).topology.num_vertices(), 12);
}

}  // namespace
}  // namespace erythro::mesh
