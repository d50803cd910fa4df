// Topology::from_triangles and make_surface: counts, the hinge convention, one test per kind of
// invalid input (each checking its own message), and the global geometric quantities.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "mesh/generators.hpp"
#include "mesh/self_intersection.hpp"
#include "mesh/surface.hpp"
#include "meshes.hpp"

namespace erythro::mesh {
namespace {

using testing::cube;
using ::testing::HasSubstr;
using testing::octahedron;
using testing::tetrahedron;

using testing::error_of;

std::string topology_error(int num_vertices, std::vector<Triangle> triangles) {
  return error_of([&] { Topology::from_triangles(num_vertices, std::move(triangles), "t.off"); });
}

std::string surface_error(const FaceList& m) {
  return error_of([&] { make_surface(m.x, m.triangles, "t.off"); });
}

// Appends `b` to `a` with b's vertex indices shifted past a's.
FaceList disjoint_union(const FaceList& a, FaceList b, const Eigen::Vector3d& shift) {
  FaceList m;
  m.x.resize(3, a.x.cols() + b.x.cols());
  m.x << a.x, (b.x.colwise() + shift);
  m.triangles = a.triangles;
  for (auto t : b.triangles) {
    for (int& v : t) v += static_cast<int>(a.x.cols());
    m.triangles.push_back(t);
  }
  return m;
}

void expect_counts(const Topology& top, int v, int f) {
  EXPECT_EQ(top.num_vertices(), v);
  EXPECT_EQ(top.num_triangles(), f);
  EXPECT_EQ(top.num_links(), 3 * f / 2);  // closed: every link is shared by two plaquettes
  EXPECT_EQ(top.num_hinges(), top.num_links());
  EXPECT_EQ(top.euler_characteristic(), 2);
  EXPECT_EQ(std::accumulate(top.degree().begin(), top.degree().end(), 0), 2 * top.num_links());
}

TEST(Topology, TetrahedronCounts) {
  const FaceList m = tetrahedron();
  const Topology top = Topology::from_triangles(4, m.triangles);
  expect_counts(top, 4, 4);
  for (int d : top.degree()) EXPECT_EQ(d, 3);
}

TEST(Topology, OctahedronCounts) {
  const FaceList m = octahedron();
  const Topology top = Topology::from_triangles(6, m.triangles);
  expect_counts(top, 6, 8);
  for (int d : top.degree()) EXPECT_EQ(d, 4);
}

// True if triangle t runs from a to b along one of its edges.
bool has_directed_edge(const Triangle& t, int a, int b) {
  for (int k = 0; k < 3; ++k)
    if (t[k] == a && t[(k + 1) % 3] == b) return true;
  return false;
}

TEST(Topology, HingeConvention) {
  for (const FaceList& m : {tetrahedron(), octahedron(), cube()}) {
    const Topology top = Topology::from_triangles(static_cast<int>(m.x.cols()), m.triangles);
    const auto& tris = top.triangles();
    for (int i = 0; i < top.num_hinges(); ++i) {
      const Hinge& h = top.hinges()[i];
      EXPECT_EQ(top.links()[i][0], h.a);
      EXPECT_EQ(top.links()[i][1], h.b);
      EXPECT_LT(h.a, h.b);
      EXPECT_NE(h.alpha, h.beta);
      EXPECT_TRUE(has_directed_edge(tris[h.alpha], h.a, h.b)) << "hinge " << i;
      EXPECT_TRUE(has_directed_edge(tris[h.beta], h.b, h.a)) << "hinge " << i;
      // c and d: the third vertices, so alpha = (a,b,c) and beta = (b,a,d) up to rotation.
      EXPECT_TRUE(has_directed_edge(tris[h.alpha], h.b, h.c));
      EXPECT_TRUE(has_directed_edge(tris[h.beta], h.a, h.d));
      EXPECT_NE(h.c, h.d);
    }
    for (int t = 0; t < top.num_triangles(); ++t)
      for (int k = 0; k < 3; ++k) {
        const int l = top.triangle_links()[t][k];
        ASSERT_GE(l, 0);
        const int p = tris[t][(k + 1) % 3], q = tris[t][(k + 2) % 3];
        EXPECT_EQ(top.links()[l], (Link{std::min(p, q), std::max(p, q)}));
        EXPECT_TRUE(top.hinges()[l].alpha == t || top.hinges()[l].beta == t);
      }
  }
}

TEST(TopologyErrors, IndexOutOfRange) {
  auto tris = tetrahedron().triangles;
  tris[2][1] = 7;
  EXPECT_THAT(topology_error(4, tris),
              HasSubstr("t.off: triangle 2 (0 7 2) refers to vertex 7, but there are only 4"));
}

TEST(TopologyErrors, DegenerateFace) {
  auto tris = tetrahedron().triangles;
  tris[1] = {0, 1, 1};
  EXPECT_THAT(topology_error(4, tris), HasSubstr("triangle 1 (0 1 1) is degenerate"));
}

TEST(TopologyErrors, DuplicateFace) {
  auto tris = octahedron().triangles;
  tris.push_back({tris[3][1], tris[3][0], tris[3][2]});  // same vertices, other orientation
  EXPECT_THAT(topology_error(6, tris), HasSubstr("duplicates triangle"));
}

TEST(TopologyErrors, OpenSurface) {
  auto tris = octahedron().triangles;
  tris.pop_back();
  EXPECT_THAT(topology_error(6, tris), HasSubstr("the surface is open"));
}

TEST(TopologyErrors, NonManifoldEdge) {
  // A fin on edge 0-1 of the tetrahedron: three triangles on that edge. (Its other edges are
  // open too, but edge 0-1 comes first.)
  auto tris = tetrahedron().triangles;
  tris.push_back({0, 1, 4});
  EXPECT_THAT(topology_error(5, tris),
              HasSubstr("edge 0-1 is shared by 3 triangles (non-manifold)"));
}

TEST(TopologyErrors, InconsistentOrientation) {
  auto tris = octahedron().triangles;
  std::swap(tris[5][0], tris[5][1]);
  EXPECT_THAT(topology_error(6, tris), HasSubstr("the orientation is inconsistent"));
}

TEST(TopologyErrors, UnusedVertex) {
  FaceList m = octahedron();
  m.x.conservativeResize(3, 7);
  m.x.col(6) << 5, 5, 5;
  EXPECT_THAT(surface_error(m), HasSubstr("vertex 6 is not used by any triangle"));
}

TEST(TopologyErrors, NonManifoldVertex) {
  // Two octahedra touching at one vertex (a bowtie): one component, every edge manifold, but
  // vertex 1 (-x of the first, +x of the second) has two separate fans.
  const FaceList a = octahedron(), b = octahedron();
  FaceList m;
  m.x.resize(3, 11);
  m.x.leftCols(6) = a.x;
  m.x.rightCols(5) = b.x.rightCols(5).colwise() + Eigen::Vector3d(-2, 0, 0);
  m.triangles = a.triangles;
  for (auto t : b.triangles) {
    for (int& v : t) v = (v == 0) ? 1 : v + 5;  // b's +x is a's -x; the rest are new
    m.triangles.push_back(t);
  }
  EXPECT_THAT(surface_error(m),
              HasSubstr("vertex 1 is non-manifold: its 8 triangles form more than one fan"));
}

TEST(TopologyErrors, TwoComponents) {
  const FaceList m = disjoint_union(tetrahedron(), tetrahedron(), {5, 0, 0});
  EXPECT_THAT(surface_error(m), HasSubstr("the surface has 2 connected components"));
}

TEST(TopologyErrors, Torus) {
  // A 4x4 grid with wrap-around in both directions, two triangles per cell: genus 1.
  const int n = 4;
  auto id = [&](int i, int j) { return (i % n) * n + (j % n); };
  std::vector<Triangle> tris;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      tris.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      tris.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  EXPECT_THAT(topology_error(n * n, tris), HasSubstr("Euler characteristic 0 (genus 1)"));
}

TEST(SurfaceErrors, InwardOrientation) {
  FaceList m = octahedron();
  for (auto& t : m.triangles) std::swap(t[1], t[2]);
  EXPECT_THAT(surface_error(m), HasSubstr("the triangles are oriented inward"));
}

TEST(SurfaceErrors, ZeroAreaTriangle) {
  FaceList m = tetrahedron();
  m.x.col(3) << 0.5, 0.5, 0;  // on the segment between vertices 1 and 2
  EXPECT_THAT(surface_error(m), HasSubstr("vertices (1 2 3) has zero area"));
}

TEST(SurfaceErrors, NanCoordinate) {
  FaceList m = octahedron();
  m.x(1, 4) = std::nan("");
  EXPECT_THAT(surface_error(m), HasSubstr("t.off: vertex 4 has a non-finite coordinate"));
}

// A level-2 icosphere (162 vertices) with vertex 0 pushed through the centre to 1.5 radii on
// the far side: still closed, manifold, consistently and outward oriented and genus 0, but the
// long triangles of vertex 0's fan pierce the far side.
Surface pierced_icosphere() {
  Surface s = icosphere(2, 1.0);
  s.x.col(0) *= -1.5;
  return make_surface(s.x, s.topology.triangles(), "t.off");  // valid: the checks above pass
}

TEST(SurfaceErrors, SelfIntersection) {
  const Surface s = pierced_icosphere();
  const std::string e =
      error_of([&] { check_self_intersections(s.x, s.topology.triangles(), "t.off"); });
  EXPECT_THAT(e, ::testing::MatchesRegex("t\\.off: triangles [0-9]+ \\([0-9 ]+\\) and [0-9]+ "
                                         "\\([0-9 ]+\\) intersect \\(and [0-9]+ more pairs\\): "
                                         "the surface is self-intersecting.*"));
  // The first pair named has a triangle of vertex 0's fan (triangles are sorted, vertex 0
  // leading, so those come first).
  EXPECT_THAT(e, HasSubstr("triangles 0 (0 "));
}

TEST(Geometry, SelfIntersectionCheckAcceptsCellShapes) {
  // No false alarm on the shapes erythro uses: spheres and the biconcave disc, whose dimples
  // come within 0.8 um of each other, and the hand-made meshes.
  const Surface ico = icosphere(4, 3270.0);
  EXPECT_NO_THROW(check_self_intersections(ico.x, ico.topology.triangles(), "ico"));
  const Surface disc = map_equal_area(ico, Eq14Surface::biconcave());
  EXPECT_NO_THROW(check_self_intersections(disc.x, disc.topology.triangles(), "disc"));
  for (const FaceList& m : {tetrahedron(), octahedron(), cube()})
    EXPECT_NO_THROW(check_self_intersections(m.x, m.triangles, "small"));
}

TEST(SurfaceErrors, TooFewPositions) {
  const FaceList m = octahedron();
  const Topology top = Topology::from_triangles(6, m.triangles);
  EXPECT_THAT(error_of([&] { validate_geometry(top, m.x.leftCols(5), "t.off"); }),
              HasSubstr("5 positions given for 6 vertices"));
}

TEST(Geometry, TetrahedronAreaAndVolume) {
  const FaceList m = tetrahedron();
  const Surface s = make_surface(m.x, m.triangles);
  EXPECT_DOUBLE_EQ(total_area(s.topology, s.x), 1.5 + std::sqrt(3.0) / 2);
  EXPECT_DOUBLE_EQ(enclosed_volume(s.topology, s.x), 1.0 / 6.0);
}

TEST(Geometry, CubeAreaAndVolumeAreExact) {
  const FaceList m = cube();
  const Surface s = make_surface(m.x, m.triangles);
  EXPECT_EQ(total_area(s.topology, s.x), 6.0);
  EXPECT_EQ(enclosed_volume(s.topology, s.x), 1.0);
  // Volume is translation invariant for a closed surface (divergence theorem).
  const Points moved = s.x.colwise() + Eigen::Vector3d(10, -20, 30);
  EXPECT_NEAR(enclosed_volume(s.topology, moved), 1.0, 1e-12);
}

TEST(Geometry, DegreeHistogramSumsTo100) {
  const FaceList m = cube();
  const Topology top = Topology::from_triangles(8, m.triangles);
  const std::vector<double> h = degree_histogram(top.degree());
  EXPECT_NEAR(std::accumulate(h.begin(), h.end(), 0.0), 100.0, 1e-12);
  for (size_t d = 0; d < h.size(); ++d) {
    const auto n = std::count(top.degree().begin(), top.degree().end(), static_cast<int>(d));
    EXPECT_DOUBLE_EQ(h[d], 100.0 * static_cast<double>(n) / 8.0) << "degree " << d;
  }
  EXPECT_EQ(degree_histogram(std::vector<int>(6, 4)), (std::vector<double>{0, 0, 0, 0, 100}));
}

// An oriented triangle as its three positions, rotated to start at the smallest: the same
// plaquette whatever the vertex numbering.
using PositionTriangle = std::array<std::array<double, 3>, 3>;
std::vector<PositionTriangle> position_triangles(const Surface& s) {
  std::vector<PositionTriangle> out;
  for (const Triangle& t : s.topology.triangles()) {
    PositionTriangle p;
    for (int k = 0; k < 3; ++k) p[k] = {s.x(0, t[k]), s.x(1, t[k]), s.x(2, t[k])};
    std::rotate(p.begin(), std::min_element(p.begin(), p.end()), p.end());
    out.push_back(p);
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(Geometry, ReorderForLocalityKeepsTheSurface) {
  // Scramble the cube's numbering first, so that the reordering has something to do.
  FaceList m = cube();
  std::vector<int> perm(8);
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), std::mt19937(7));
  Points x(3, 8);
  for (int v = 0; v < 8; ++v) x.col(perm[v]) = m.x.col(v);
  for (auto& t : m.triangles)
    for (int& v : t) v = perm[v];
  const Surface s = make_surface(x, m.triangles);
  const Surface r = reorder_for_locality(s);

  EXPECT_EQ(r.topology.num_vertices(), s.topology.num_vertices());
  EXPECT_EQ(r.topology.num_triangles(), s.topology.num_triangles());
  EXPECT_EQ(r.topology.num_links(), s.topology.num_links());
  EXPECT_EQ(total_area(r.topology, r.x), total_area(s.topology, s.x));
  EXPECT_EQ(enclosed_volume(r.topology, r.x), enclosed_volume(s.topology, s.x));
  EXPECT_EQ(position_triangles(r), position_triangles(s));
  EXPECT_TRUE(std::is_sorted(r.topology.triangles().begin(), r.topology.triangles().end()));
}

// Largest index difference across a link: what the Energy's chunk windows grow with.
int bandwidth(const Topology& t) {
  int b = 0;
  for (const auto& l : t.links()) b = std::max(b, l[1] - l[0]);
  return b;
}

TEST(Geometry, ReorderForLocalityGivesANarrowBand) {
  const Surface ico = icosphere(4, 1.0);  // 2562 vertices
  std::vector<int> perm(ico.x.cols());
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), std::mt19937(3));
  Points x(3, ico.x.cols());
  for (int v = 0; v < ico.x.cols(); ++v) x.col(perm[v]) = ico.x.col(v);
  std::vector<Triangle> tris = ico.topology.triangles();
  for (auto& t : tris)
    for (int& v : t) v = perm[v];
  const Surface scrambled = make_surface(x, tris);
  const Surface r = reorder_for_locality(scrambled);
  EXPECT_GT(bandwidth(scrambled.topology), 2000);
  // Breadth-first rings: about twice the longest ring (~2 pi R / a ~ 160 vertices here).
  EXPECT_LT(bandwidth(r.topology), 400);
  EXPECT_NEAR(total_area(r.topology, r.x), total_area(ico.topology, ico.x), 1e-12);
}

}  // namespace
}  // namespace erythro::mesh
