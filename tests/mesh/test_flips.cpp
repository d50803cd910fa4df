// Tests of the Lawson edge flips (mesh/flips): after the particles of a Delaunay network move, the
// flips must recover exactly the Delaunay triangulation CGAL builds from scratch, keep the mesh
// closed, oriented and unfolded, and refuse the flips a closed manifold cannot take.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <iterator>
#include <numbers>
#include <random>
#include <unordered_map>

#include "mesh/flips.hpp"
#include "mesh/generators.hpp"
#include "meshes.hpp"

namespace erythro::mesh {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kR = 3270.0;  // nm, the paper's sphere

// For a surface star-shaped about the origin, the radial direction points out of it.
Eigen::Vector3d radial(const Eigen::Vector3d& p) {
  return p;
}

// n points uniformly at random on the sphere of radius r (seeded; the distributions' output may
// differ between standard libraries, so only inputs come from them, never expected values).
Points random_sphere_points(int n, double r, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  Points x(3, n);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d p(normal(rng), normal(rng), normal(rng));
    x.col(i) = r * p.normalized();
  }
  return x;
}

// n random points on the sphere of radius r, no two closer than dmin (dart throwing: uniform
// candidates, rejected when too close to an accepted one; a hash grid of cell dmin finds the
// neighbours). Like a liquid's particles, which their repulsion keeps apart: uniform points have
// close pairs and sliver triangles that any move folds, and no flip can unfold a tangled mesh.
Points separated_sphere_points(int n, double r, double dmin, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::unordered_map<int64_t, std::vector<int>> grid;
  auto cell = [&](const Eigen::Vector3d& p, int dx, int dy, int dz) {
    const int64_t i = int64_t(std::floor(p.x() / dmin)) + dx + (1 << 20),
                  j = int64_t(std::floor(p.y() / dmin)) + dy + (1 << 20),
                  k = int64_t(std::floor(p.z() / dmin)) + dz + (1 << 20);
    return (i << 42) | (j << 21) | k;
  };
  std::vector<Eigen::Vector3d> pts;
  while (static_cast<int>(pts.size()) < n) {
    const Eigen::Vector3d p =
        r * Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    bool free = true;
    for (int dx = -1; dx <= 1 && free; ++dx)
      for (int dy = -1; dy <= 1 && free; ++dy)
        for (int dz = -1; dz <= 1 && free; ++dz) {
          const auto it = grid.find(cell(p, dx, dy, dz));
          if (it != grid.end())
            for (int q : it->second) free = free && (pts[q] - p).norm() >= dmin;
        }
    if (!free) continue;
    grid[cell(p, 0, 0, 0)].push_back(static_cast<int>(pts.size()));
    pts.push_back(p);
  }
  Points x(3, n);
  for (int i = 0; i < n; ++i) x.col(i) = pts[i];
  return x;
}

// Moves every point within the tangent plane of `normal` at it, uniformly over the disc of radius
// `step` (nm), then hands it to `back` to put it back on the surface. A bounded step, because a
// Gaussian's tail folds some triangles of any mesh.
template <class Normal, class Back>
Points jitter(const Points& x, double step, uint64_t seed, Normal normal, Back back) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Points y = x;
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    const Eigen::Vector3d n = normal(i).normalized();
    const Eigen::Vector3d t1 = n.unitOrthogonal(), t2 = n.cross(t1);
    const double rho = step * std::sqrt(u(rng)), phi = 2 * kPi * u(rng);
    y.col(i) = back(Eigen::Vector3d(x.col(i) + rho * (std::cos(phi) * t1 + std::sin(phi) * t2)));
  }
  return y;
}

Points jitter_on_sphere(const Points& x, double r, double step, uint64_t seed) {
  return jitter(
      x, step, seed, [&](Eigen::Index i) { return Eigen::Vector3d(x.col(i)); },
      [&](const Eigen::Vector3d& p) { return Eigen::Vector3d(r * p.normalized()); });
}

// A typical link length of n points spread evenly over area A: the side of the equilateral
// triangle of area A / (2n) (a closed genus-0 mesh has 2n - 4 triangles).
double typical_spacing(double area, int n) {
  return std::sqrt(4 * area / (2 * n * std::sqrt(3.0)));
}

// Fraction of the links of `t` that are also links of `ref`.
double shared_links(const Topology& t, const Topology& ref) {
  std::vector<Link> a = t.links(), b = ref.links();
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  std::vector<Link> common;
  std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(common));
  return double(common.size()) / double(b.size());
}

// ---------------------------------------------------------------------------------------------
// projected_sphere: the flips' fixed point is CGAL's triangulation, exactly

TEST(Flips, ProjectedSphereRecoversDelaunayAfterMoves) {
  const int n = 4000;
  const double s = typical_spacing(4 * kPi * kR * kR, n);
  const Points x0 = separated_sphere_points(n, kR, 0.6 * s, 11);
  const Surface start = triangulate_star_shaped(x0, "random points");
  for (uint64_t seed : {1, 2, 3}) {
    const Points x1 = jitter_on_sphere(x0, kR, 0.3 * s, 100 + seed);
    FlipMesh m(start.topology);
    ASSERT_GT(m.count_non_delaunay(x1, FlipCriterion::projected_sphere), 0);
    const int flips = m.flip_to_delaunay(x1, FlipCriterion::projected_sphere);
    EXPECT_GT(flips, 0);
    const Topology t = m.topology();
    const Surface ref = triangulate_star_shaped(x1, "moved points");
    EXPECT_EQ(t.triangles(), ref.topology.triangles()) << "seed " << seed;
    EXPECT_EQ(m.count_non_delaunay(x1, FlipCriterion::projected_sphere), 0);
    EXPECT_EQ(m.count_folded(x1, radial), 0);
    EXPECT_EQ(t.euler_characteristic(), 2);
    // The degrees kept by the FlipMesh are those of the triangulation.
    EXPECT_EQ(m.degrees(), t.degree());
  }
}

TEST(Flips, DelaunayInputNeedsNoFlip) {
  const Points x = random_sphere_points(500, kR, 5);
  const Surface s = triangulate_star_shaped(x);
  FlipMesh m(s.topology);
  EXPECT_EQ(m.count_non_delaunay(x, FlipCriterion::projected_sphere), 0);
  EXPECT_EQ(m.flip_to_delaunay(x, FlipCriterion::projected_sphere), 0);
  EXPECT_EQ(m.topology().triangles(), s.topology.triangles());
}

TEST(Flips, MaxFlipsStopsEarlyAndResumes) {
  const int n = 1000;
  const double s = typical_spacing(4 * kPi * kR * kR, n);
  const Points x0 = separated_sphere_points(n, kR, 0.6 * s, 21);
  const Surface start = triangulate_star_shaped(x0);
  const Points x1 = jitter_on_sphere(x0, kR, 0.3 * s, 22);
  FlipMesh m(start.topology);
  EXPECT_EQ(m.flip_to_delaunay(x1, FlipCriterion::projected_sphere, 0), 0);
  EXPECT_EQ(m.flip_to_delaunay(x1, FlipCriterion::projected_sphere, 5), 5);
  EXPECT_GT(m.count_non_delaunay(x1, FlipCriterion::projected_sphere), 0);
  EXPECT_NO_THROW(m.topology());  // a valid closed mesh after any number of flips
  m.flip_to_delaunay(x1, FlipCriterion::projected_sphere);
  EXPECT_EQ(m.topology().triangles(), triangulate_star_shaped(x1).topology.triangles());
}

// ---------------------------------------------------------------------------------------------
// angles: any surface

TEST(Flips, AnglesOnSphereAgreeWithCgal) {
  const int n = 4000;
  const double s = typical_spacing(4 * kPi * kR * kR, n);
  const Points x0 = separated_sphere_points(n, kR, 0.6 * s, 31);
  const Surface start = triangulate_star_shaped(x0);
  const Points x1 = jitter_on_sphere(x0, kR, 0.3 * s, 32);
  FlipMesh m(start.topology);
  EXPECT_GT(m.flip_to_delaunay(x1, FlipCriterion::angles), 0);
  EXPECT_EQ(m.count_non_delaunay(x1, FlipCriterion::angles), 0);
  EXPECT_EQ(m.count_folded(x1, radial), 0);
  const Topology t = m.topology();
  EXPECT_EQ(t.euler_characteristic(), 2);
  // For points on one sphere the 3-D angle test and the spherical circumcircle test agreed on
  // every one of 1e6 random quads we tried (both are 0 on the same cocircular quads); the 1%
  // margin leaves room for ties decided by round-off.
  const double shared = shared_links(t, triangulate_star_shaped(x1).topology);
  EXPECT_GE(shared, 0.99);
  std::cout << "[ info     ] angles vs CGAL sphere Delaunay: " << 100 * shared
            << "% of links shared\n";
}

TEST(Flips, AnglesOnJitteredBiconcave) {
  const Eq14Surface b = Eq14Surface::biconcave();
  const Surface cell = map_equal_area(icosphere(4, kR), b);  // 2562 vertices
  const int n = cell.topology.num_vertices();
  // Vertex normals (sum of the incident triangles' area vectors) give the tangent planes.
  Points normal = Points::Zero(3, n);
  for (const auto& f : cell.topology.triangles()) {
    const Eigen::Vector3d a = cell.x.col(f[0]), bb = cell.x.col(f[1]), c = cell.x.col(f[2]);
    const Eigen::Vector3d area = (bb - a).cross(c - a);
    for (int v : f) normal.col(v) += area;
  }
  const double spacing = typical_spacing(b.area(), n);
  const Points x = jitter(
      cell.x, 0.3 * spacing, 41, [&](Eigen::Index i) { return Eigen::Vector3d(normal.col(i)); },
      [&](const Eigen::Vector3d& p) { return b.project_radially(p); });
  FlipMesh m(cell.topology);
  ASSERT_EQ(m.count_folded(x, radial), 0);  // the jitter itself folds nothing
  const int before = m.count_non_delaunay(x, FlipCriterion::angles);
  EXPECT_GT(before, 0);
  // The count agrees with the definition, the angle sum of each hinge by atan2.
  int by_definition = 0;
  for (const Hinge& h : cell.topology.hinges()) {
    const Eigen::Vector3d a = x.col(h.a), bb = x.col(h.b), c = x.col(h.c), d = x.col(h.d);
    auto angle = [](const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
      return std::atan2(u.cross(v).norm(), u.dot(v));
    };
    by_definition += angle(a - c, bb - c) + angle(a - d, bb - d) > kPi;
  }
  EXPECT_EQ(before, by_definition);
  EXPECT_GT(m.flip_to_delaunay(x, FlipCriterion::angles), 0);
  EXPECT_EQ(m.count_non_delaunay(x, FlipCriterion::angles), 0) << before << " before";
  EXPECT_EQ(m.count_folded(x, radial), 0);
  Topology t;
  ASSERT_NO_THROW(t = m.topology("flipped biconcave"));
  EXPECT_EQ(t.euler_characteristic(), 2);
  EXPECT_NEAR(total_area(t, x) / total_area(cell.topology, x), 1.0, 0.01);
  EXPECT_NEAR(total_area(t, x) / b.area(), 1.0, 0.01);
  EXPECT_GT(enclosed_volume(t, x), 0);  // still outward
}

// Coplanar squares are cocircular: both diagonals are equally Delaunay, and round-off must not
// make them flip (for either criterion: the cube's corners are also cospherical).
TEST(Flips, CocircularQuadsDoNotFlip) {
  const FaceList c = testing::cube();
  const Points x = c.x.colwise() - Eigen::Vector3d(0.5, 0.5, 0.5);
  const Surface s = make_surface(x, c.triangles, "cube");
  for (FlipCriterion crit : {FlipCriterion::angles, FlipCriterion::projected_sphere}) {
    FlipMesh m(s.topology);
    EXPECT_EQ(m.count_non_delaunay(x, crit), 0);
    EXPECT_EQ(m.flip_to_delaunay(x, crit), 0);
    EXPECT_EQ(m.topology().triangles(), s.topology.triangles());
  }
}

// ---------------------------------------------------------------------------------------------
// Forbidden flips and bookkeeping

TEST(Flips, TetrahedronNeverFlips) {
  // Vertex 0 pushed close to the middle of link 1-2: the angle opposite that link at 0 is nearly
  // pi, so the link is far from Delaunay, but every vertex has degree 3 (and the other diagonal,
  // 0-3, is already a link): no flip is allowed.
  FaceList tet = testing::tetrahedron();
  tet.x.col(0) << 0.45, 0.45, 0.02;
  const Surface s = make_surface(tet.x, tet.triangles, "flat tetrahedron");
  FlipMesh m(s.topology);
  EXPECT_GE(m.count_non_delaunay(s.x, FlipCriterion::angles), 1);
  EXPECT_EQ(m.flip_to_delaunay(s.x, FlipCriterion::angles), 0);
  EXPECT_EQ(m.flip_to_delaunay(s.x, FlipCriterion::projected_sphere), 0);
  EXPECT_EQ(m.topology().triangles(), s.topology.triangles());
  EXPECT_EQ(m.degrees(), std::vector<int>(4, 3));
}

// A bipyramid over a long thin rectangle (the octahedron's combinatorics, poles at z = +-0.3):
// both long equator links, C-D and A-B, see nearly pi at each pole. Flipping either joins the
// poles; the other would then need a second pole-to-pole link. Only the edge-existence test
// forbids it (its end vertices keep degree 4, and its flip would not fold).
TEST(Flips, ExistingLinkIsNotDoubled) {
  FaceList o = testing::octahedron();
  // Octahedron vertices: 0 +x, 1 -x, 2 +y, 3 -y, 4 +z, 5 -z; the equator 0, 2, 1, 3 runs
  // counter-clockwise about +z, and keeps doing so here: B, C, D, A.
  o.x.col(0) << 1, -0.1, 0;   // B
  o.x.col(2) << 1, 0.1, 0;    // C
  o.x.col(1) << -1, 0.1, 0;   // D
  o.x.col(3) << -1, -0.1, 0;  // A
  o.x.col(4) << 0, 0, 0.3;
  o.x.col(5) << 0, 0, -0.3;
  const Surface s = make_surface(o.x, o.triangles, "thin bipyramid");
  FlipMesh m(s.topology);
  EXPECT_EQ(m.count_non_delaunay(s.x, FlipCriterion::angles), 2);
  EXPECT_EQ(m.flip_to_delaunay(s.x, FlipCriterion::angles), 1);
  EXPECT_EQ(m.count_non_delaunay(s.x, FlipCriterion::angles), 1);
  Topology t;
  ASSERT_NO_THROW(t = m.topology());  // from_triangles would reject a doubled link
  EXPECT_EQ(t.num_links(), 12);
  const std::vector<Link>& links = t.links();
  EXPECT_NE(std::find(links.begin(), links.end(), Link{4, 5}), links.end());
}

TEST(Flips, TrianglesAndDegreesTrackTheTopology) {
  const Surface ico = icosphere(2, kR);
  FlipMesh m(ico.topology);
  EXPECT_EQ(m.num_vertices(), ico.topology.num_vertices());
  EXPECT_EQ(m.triangles(), ico.topology.triangles());
  EXPECT_EQ(m.degrees(), ico.topology.degree());
  EXPECT_EQ(m.topology("copy").triangles(), ico.topology.triangles());
}

TEST(Flips, BadPositions) {
  const Surface ico = icosphere(1, kR);
  FlipMesh m(ico.topology);
  const Points few = ico.x.leftCols(10);
  const std::string msg =
      testing::error_of([&] { m.count_non_delaunay(few, FlipCriterion::angles); });
  EXPECT_NE(msg.find("10 positions"), std::string::npos) << msg;
  Points bad = ico.x;
  bad(1, 7) = std::nan("");
  const std::string nan_msg =
      testing::error_of([&] { m.flip_to_delaunay(bad, FlipCriterion::angles); });
  EXPECT_NE(nan_msg.find("vertex 7"), std::string::npos) << nan_msg;
  Points origin = ico.x;
  origin.col(3).setZero();
  EXPECT_THROW(m.flip_to_delaunay(origin, FlipCriterion::projected_sphere), Error);
}

}  // namespace
}  // namespace erythro::mesh
