// The liquefied network generator end to end on small spheres: it melts, keeps the topology
// Delaunay by flips, quenches, and the two liquids give the coordination they are chosen for.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "mesh/closest_point.hpp"
#include "mesh/generators.hpp"
#include "mesh/liquefy.hpp"
#include "mesh/network_stats.hpp"

namespace erythro::mesh {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The paper's construction scaled down: an icosahedron network of `level` with the paper's share
// of vertices deleted (12,289 / 40,962), on a sphere whose final radius gives the paper's
// density (28,673 particles on 3.27 um), starting 3.98 / 3.27 larger.
struct SmallSphere {
  Surface start;
  double r0, r1;
};
SmallSphere small_sphere(int level, uint64_t seed) {
  Surface ico = icosphere(level, 1000);
  const int n0 = ico.topology.num_vertices();
  const int del = static_cast<int>(std::lround(n0 * 12289.0 / 40962));
  SmallSphere s;
  s.r1 = 3270 * std::sqrt((n0 - del) / 28673.0);
  s.r0 = s.r1 * 3.98 / 3.27;
  ico.x *= s.r0 / 1000;
  s.start = decimate(ico, del, seed);
  return s;
}

LiquefySchedule sphere_schedule(double r0, double r1) {
  LiquefySchedule q;
  q.surface = [r0, r1](double t) {
    return std::make_shared<const Eq14ParticleSurface>(Eq14Surface{r0 + t * (r1 - r0), 1, 0, 0});
  };
  q.transform_steps = 2000;
  q.kT_start = 0.8;
  q.kT_step = 0.4;
  q.stage_steps = 1000;
  q.equilibrate_steps = 2000;
  return q;
}

std::vector<Triangle> sorted(std::vector<Triangle> t) {
  std::sort(t.begin(), t.end());
  return t;
}

TEST(Liquefy, LennardJonesMeltsAndQuenchesToADelaunayTriangularNetwork) {
  const SmallSphere s = small_sphere(3, 1);  // 449 particles
  const LiquidPotential p = LiquidPotential::lennard_jones(75.0);
  std::vector<LiquefyStage> log;
  const LiquefyResult r = liquefy(s.start, p, sphere_schedule(s.r0, s.r1), 7,
                                  [&](const LiquefyStage& st) { log.push_back(st); });
  ASSERT_FALSE(log.empty());
  // Melting: the last heating stage diffuses (MSD linear in time), above kT_start.
  const auto heat_end =
      std::find_if(log.rbegin(), log.rend(), [](const auto& st) { return st.phase == "heat"; });
  ASSERT_NE(heat_end, log.rend());
  EXPECT_GE(heat_end->msd_slope, 0.8);
  EXPECT_GE(heat_end->msd_a0sq, 0.5);
  EXPECT_GT(r.kT_melt, 0.8);
  EXPECT_TRUE(r.quench.converged);
  EXPECT_GT(r.flips, 100);
  // Every particle on the final sphere, and the flipped topology is exactly CGAL's Delaunay
  // triangulation of the quenched positions.
  const Eigen::ArrayXd radius = r.network.x.colwise().norm().transpose().array();
  EXPECT_LT((radius - s.r1).abs().maxCoeff(), 1e-6);
  const Surface delaunay = triangulate_star_shaped(r.network.x);
  EXPECT_EQ(sorted(r.network.topology.triangles()), sorted(delaunay.topology.triangles()));
  // The LJ inherent structure is a close-packed (degree-6 dominated) network at spacing ~ a0.
  const std::vector<int> degree =
      link_degrees(r.network.topology.num_vertices(), links_within(r.network.x, 103));
  const double d6 = std::count(degree.begin(), degree.end(), 6) * 100.0 / degree.size();
  EXPECT_GT(d6, 70);
  double mean_link = 0;
  for (const Link& l : r.network.topology.links())
    mean_link += (r.network.x.col(l[0]) - r.network.x.col(l[1])).norm();
  mean_link /= r.network.topology.num_links();
  EXPECT_NEAR(mean_link, 75, 4);
}

TEST(Liquefy, StillingerWeberAtTheDegree4DensityGivesLowerCoordination) {
  // The paper's degree-4 network: 4,301 of the 28,673 LJ particles deleted, the SW liquid on
  // the final sphere. Its angular term opens the network: mean R_C degree well below 6.
  const SmallSphere s = small_sphere(3, 2);
  Surface start = s.start;
  start.x *= s.r1 / s.r0;
  start = decimate(
      start, static_cast<int>(std::lround(start.topology.num_vertices() * 4301.0 / 28673)), 3);
  LiquidPotential p = LiquidPotential::lennard_jones(75.0);
  p.kind = LiquidKind::stillinger_weber;
  p.sw_theta0_deg = 90;
  p.sw_lambda = 60;
  LiquefySchedule q = sphere_schedule(s.r1, s.r1);
  q.transform_steps = 0;
  q.detect_melting = false;
  q.kT_start = 0.3;
  q.equilibrate_steps = 3000;
  q.dynamics.dt = 0.003;
  const LiquefyResult r = liquefy(start, p, q, 5);
  const std::vector<int> degree =
      link_degrees(r.network.topology.num_vertices(), links_within(r.network.x, 103));
  double mean = 0;
  for (int d : degree) mean += d;
  mean /= degree.size();
  EXPECT_LT(mean, 4.6);
  EXPECT_GT(mean, 3.0);
  const double d4 = std::count(degree.begin(), degree.end(), 4) * 100.0 / degree.size();
  EXPECT_GT(d4, 35);
}

TEST(Liquefy, MorphCarriesTheNetworkOntoTheBiconcaveSurface) {
  // Sphere -> biconcave (Eq. 14 linear schedule): area nearly kept, volume falls, every vertex
  // on the final analytic surface, topology valid (angle-Delaunay flips).
  const SmallSphere s = small_sphere(3, 4);
  Surface start = s.start;
  start.x *= s.r1 / s.r0;
  // The morph at the small size: the Eq. 14 parameters scaled to this sphere.
  const double scale = s.r1 / 3270.0;
  LiquefySchedule q = sphere_schedule(s.r1, s.r1);
  q.surface = [scale](double t) {
    Eq14Surface e = Eq14Surface::morph(t);
    e.R *= scale;
    return std::make_shared<const Eq14ParticleSurface>(e);
  };
  q.detect_melting = false;
  q.kT_start = 1.5;
  q.transform_steps = 3000;
  q.equilibrate_steps = 500;
  q.criterion = FlipCriterion::angles;
  const LiquefyResult r = liquefy(start, LiquidPotential::lennard_jones(75.0), q, 3);
  Eq14Surface final = Eq14Surface::biconcave();
  final.R *= scale;
  double worst = 0;
  for (int i = 0; i < r.network.x.cols(); ++i)
    worst = std::max(worst, final.distance(r.network.x.col(i)));
  EXPECT_LT(worst, 1e-3);
  const double area = total_area(r.network.topology, r.network.x);
  EXPECT_NEAR(area / final.area(), 1, 0.03);
  const double v_sphere = 4.0 / 3 * kPi * std::pow(s.r1, 3);
  EXPECT_NEAR(enclosed_volume(r.network.topology, r.network.x) / v_sphere,
              final.volume() / v_sphere, 0.03);
  EXPECT_EQ(r.network.topology.euler_characteristic(), 2);
}

// Shear of a triangle mesh: sum over triangles of (sum l^2 / (2 sqrt 3) - 2 A), zero only when
// every triangle is equilateral (studies/network.hpp has the energy with a modulus).
double triangle_shear(const Topology& topo, const Points& x) {
  double e = 0;
  for (const Triangle& t : topo.triangles()) {
    const Eigen::Vector3d a = x.col(t[0]), b = x.col(t[1]), c = x.col(t[2]);
    e += ((b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm()) /
             (2 * std::sqrt(3.0)) -
         (b - a).cross(c - a).norm();
  }
  return e;
}

TEST(Liquefy, ReliquefiesANetworkOnItsOwnTriangulatedShape) {
  // Beyond the paper: a network whose triangles are sheared (the icosahedron network mapped by
  // equal areas onto a small biconcave shape: stretched at the rim) remodels as a liquid held
  // on its own mesh, with flips by the surface's angle criterion. The shape stays; the shear
  // drops.
  Eq14Surface shape = Eq14Surface::biconcave();
  shape.R *= 0.25;
  const Surface sheared = map_equal_area(icosphere(3, shape.R), shape);
  const double area = total_area(sheared.topology, sheared.x);
  const double a0 = std::sqrt(2 * area / (std::sqrt(3.0) * sheared.topology.num_vertices()));
  LiquefySchedule q;
  auto mesh = std::make_shared<const TriangleMeshParticleSurface>(sheared);
  q.surface = [mesh](double) { return mesh; };
  q.transform_steps = 0;
  q.detect_melting = false;
  q.kT_start = 1.4;
  q.equilibrate_steps = 1000;
  q.flip_every = 5;
  q.criterion = FlipCriterion::angles;
  q.lattice_constant_nm = a0;
  q.quench.energy_tolerance = 1e-6;
  q.quench.progress_every = 1000;
  long quench_steps = 0;
  q.quench.progress = [&](const QuenchReport& rep) { quench_steps = rep.steps; };
  const LiquefyResult r = liquefy(sheared, LiquidPotential::lennard_jones(a0), q, 8);
  EXPECT_TRUE(r.quench.converged) << r.quench.steps << " quench steps";
  EXPECT_GT(r.flips, 50);
  EXPECT_LT(triangle_shear(r.network.topology, r.network.x),
            0.5 * triangle_shear(sheared.topology, sheared.x));
  // Still on the original shape, and Delaunay on it.
  const TriangleMeshSurface original(sheared);
  double worst = 0;
  for (int i = 0; i < r.network.x.cols(); ++i)
    worst =
        std::max(worst, (original.closest(r.network.x.col(i)).point - r.network.x.col(i)).norm());
  EXPECT_LT(worst, 1e-9 * shape.R);
  EXPECT_EQ(FlipMesh(r.network.topology).count_non_delaunay(r.network.x, FlipCriterion::angles), 0);
  EXPECT_NEAR(total_area(r.network.topology, r.network.x) / area, 1, 0.02);
}

TEST(Liquefy, ReportsALiquidThatNeverMelts) {
  const SmallSphere s = small_sphere(2, 1);
  LiquefySchedule q = sphere_schedule(s.r1, s.r1);
  Surface start = s.start;
  start.x *= s.r1 / s.r0;
  q.transform_steps = 0;
  q.kT_start = 0.01;
  q.kT_step = 0.01;
  q.kT_max = 0.02;
  q.stage_steps = 200;
  try {
    liquefy(start, LiquidPotential::lennard_jones(75.0), q, 1);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("did not melt"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace erythro::mesh
