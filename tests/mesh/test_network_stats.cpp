// Network statistics: the R_C link rule against known topologies (a flat triangular patch, the
// icosahedron network) and brute force, link degrees, g(r) of a lattice and of an ideal gas,
// and the two network writers (VTK lines, vertex CSV).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <regex>
#include <sstream>

#include "base/csv.hpp"
#include "mesh/generators.hpp"
#include "mesh/network_stats.hpp"
#include "meshes.hpp"

namespace erythro::mesh {
namespace {

namespace fs = std::filesystem;
using testing::error_of;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

constexpr double kSpacing = 75.0;  // nm, the paper's L0

// The icosahedron network of `level` with its mean link length scaled to kSpacing.
Surface icosphere_at_spacing(int level) {
  const Surface unit = icosphere(level, 1.0);
  double sum = 0;
  for (const Link& l : unit.topology.links()) sum += (unit.x.col(l[0]) - unit.x.col(l[1])).norm();
  return icosphere(level, kSpacing * unit.topology.num_links() / sum);
}

// n x n points of a flat triangular lattice of spacing a, row by row.
Points triangular_patch(int n, double a) {
  Points x(3, n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      x.col(i * n + j) << a * (j + 0.5 * (i % 2)), a * std::sqrt(3.0) / 2 * i, 0;
  return x;
}

std::vector<Link> brute_force_links(const Points& x, double cutoff) {
  std::vector<Link> out;
  for (int i = 0; i < x.cols(); ++i)
    for (int j = i + 1; j < x.cols(); ++j)
      if ((x.col(i) - x.col(j)).squaredNorm() < cutoff * cutoff) out.push_back({i, j});
  return out;
}

TEST(NetworkStats, TriangularPatchHasDegreeSixInside) {
  const int n = 12;
  const Points x = triangular_patch(n, kSpacing);
  const std::vector<Link> links = links_within(x, 1.2 * kSpacing);
  EXPECT_EQ(links, brute_force_links(x, 1.2 * kSpacing));
  EXPECT_TRUE(std::is_sorted(links.begin(), links.end()));
  // Links of a triangular n x n patch: n-1 along each row, 2n-1 between consecutive rows.
  EXPECT_EQ(links.size(), static_cast<size_t>(n * (n - 1) + (n - 1) * (2 * n - 1)));
  const std::vector<int> degree = link_degrees(n * n, links);
  for (int i = 1; i < n - 1; ++i)
    for (int j = 1; j < n - 1; ++j) EXPECT_EQ(degree[i * n + j], 6) << i << ", " << j;
  EXPECT_EQ(degree[0], 2);  // the corner of an even row has one row neighbour, one above
  // Below the lattice spacing nothing links; the second shell (sqrt 3 a) joins above it.
  EXPECT_TRUE(links_within(x, 0.99 * kSpacing).empty());
  const std::vector<int> two_shells = link_degrees(n * n, links_within(x, 1.8 * kSpacing));
  EXPECT_EQ(two_shells[(n / 2) * n + n / 2], 12);
}

TEST(NetworkStats, IcosphereLinksAreItsTopology) {
  const Surface s = icosphere_at_spacing(4);  // 2562 vertices: degrees 5 (12 of them) and 6
  std::vector<Link> expected = s.topology.links();
  std::sort(expected.begin(), expected.end());
  const std::vector<Link> links = links_within(s.x, 1.2 * kSpacing);
  EXPECT_EQ(links, expected);
  const std::vector<int> degree = link_degrees(s.topology.num_vertices(), links);
  EXPECT_EQ(degree, s.topology.degree());
  EXPECT_EQ(std::count(degree.begin(), degree.end(), 5), 12);
}

TEST(NetworkStats, LinksWithinMatchesBruteForce) {
  // Random points in a thin shell, and in a box so wide against the cutoff that the cell list
  // has to coarsen its grid: both must find exactly the brute-force pairs.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> uniform(-1, 1);
  Points shell(3, 600), box(3, 300);
  for (int i = 0; i < shell.cols(); ++i) {
    Eigen::Vector3d p(gauss(rng), gauss(rng), gauss(rng));
    shell.col(i) = p.normalized() * (1000 + 20 * uniform(rng));
  }
  for (int i = 0; i < box.cols(); ++i)
    box.col(i) << 1e5 * uniform(rng), 1e5 * uniform(rng), 1e5 * uniform(rng);
  for (double cutoff : {50.0, 150.0, 3000.0}) {
    EXPECT_EQ(links_within(shell, cutoff), brute_force_links(shell, cutoff)) << cutoff;
    EXPECT_EQ(links_within(box, cutoff * 20), brute_force_links(box, cutoff * 20)) << cutoff;
  }
  EXPECT_TRUE(links_within(Points(3, 0), 10).empty());
}

TEST(NetworkStats, RejectsBadInput) {
  const Points x = triangular_patch(3, kSpacing);
  EXPECT_THAT(error_of([&] { links_within(x, 0); }), HasSubstr("must be positive"));
  EXPECT_THAT(error_of([&] { links_within(x, std::nan("")); }), HasSubstr("must be positive"));
  Points bad = x;
  bad(1, 4) = std::numeric_limits<double>::infinity();
  EXPECT_THAT(error_of([&] { links_within(bad, 100); }), HasSubstr("point 4 has a non-finite"));
  EXPECT_THAT(error_of([&] {
                link_degrees(3, {{0, 1}, {1, 3}});
              }),
              HasSubstr("link 1 (1, 3) has a vertex index out of range (there are 3 vertices)"));
  EXPECT_THAT(error_of([&] { link_degrees(3, {{2, 2}}); }), HasSubstr("joins vertex 2 to itself"));
  EXPECT_THAT(error_of([&] { radial_distribution(x, 0, 100, 10); }), HasSubstr("the area"));
  EXPECT_THAT(error_of([&] { radial_distribution(x, 1e4, -1, 10); }), HasSubstr("r_max"));
  EXPECT_THAT(error_of([&] { radial_distribution(x, 1e4, 100, 2); }), HasSubstr("3 bins"));
  EXPECT_THAT(error_of([&] { radial_distribution(x.leftCols(1), 1e4, 100, 10); }),
              HasSubstr("at least 2 points"));
  EXPECT_THAT(error_of([&] { radial_distribution(x, 1e4, 50, 10); }),
              HasSubstr("no pair of points is closer than r_max = 50 nm"));
}

TEST(NetworkStats, LatticeRadialDistributionHasItsFirstMinimumBetweenShells) {
  const Surface s = icosphere_at_spacing(5);  // 10,242 vertices
  const double radius = s.x.col(0).norm(), area = 4 * std::numbers::pi * radius * radius;
  // Bins of 3.75 nm: finer ones (1.5 nm) resolve the icosahedron network's two families of
  // link lengths (68-72 and 77-82 nm), and the minimum is then the gap between them.
  const RadialDistribution rdf = radial_distribution(s.x, area, 2.5 * kSpacing, 50);
  ASSERT_EQ(rdf.r_nm.size(), 50u);
  ASSERT_EQ(rdf.g.size(), 50u);
  EXPECT_DOUBLE_EQ(rdf.r_nm[0], 1.875);
  EXPECT_NEAR(rdf.first_peak_nm, kSpacing, 0.1 * kSpacing);
  EXPECT_GT(rdf.first_minimum_nm, 1.1 * kSpacing);
  EXPECT_LT(rdf.first_minimum_nm, std::sqrt(3.0) * kSpacing);
  // The first shell holds ~6 neighbours: integral of rho g 2 pi r dr up to the minimum.
  const double rho = s.x.cols() / area, dr = rdf.r_nm[1] - rdf.r_nm[0];
  double neighbours = 0;
  for (size_t k = 0; rdf.r_nm[k] < rdf.first_minimum_nm; ++k)
    neighbours += rho * rdf.g[k] * 2 * std::numbers::pi * rdf.r_nm[k] * dr;
  EXPECT_NEAR(neighbours, 6.0, 0.01);  // 12 of the 10,242 vertices have 5
  // Cut off before the second shell, g never rises again: no first minimum to report.
  EXPECT_THAT(error_of([&] { radial_distribution(s.x, area, 1.3 * kSpacing, 26); }),
              HasSubstr("no minimum after its first peak"));
}

TEST(NetworkStats, IdealGasHasNoFirstMinimum) {
  // Uniform random points on a sphere: g = 1 at every r up to noise (the normalisation is
  // checked by the lattice's 6 neighbours above), so no structure to find a minimum in.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> gauss;
  const double radius = 3270;
  Points x(3, 20000);
  for (int i = 0; i < x.cols(); ++i)
    x.col(i) = Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized() * radius;
  const double area = 4 * std::numbers::pi * radius * radius;
  EXPECT_THAT(error_of([&] { radial_distribution(x, area, 300, 30); }),
              HasSubstr("no minimum after its first peak"));
}

// Each test gets its own empty directory, removed afterwards.
class NetworkFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("erythro_network_stats_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  static std::string read(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  std::vector<std::string> files() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename());
    return names;
  }
  // The value of attribute `name` of the first element that has it.
  static std::string attribute(const std::string& xml, const std::string& name) {
    std::smatch m;
    if (!std::regex_search(xml, m, std::regex(" " + name + "=\"([^\"]*)\""))) return "";
    return m[1];
  }
  fs::path dir_;
};

TEST_F(NetworkFiles, LinksVtpHoldsPointsVertsAndLines) {
  const Surface s = icosphere_at_spacing(2);  // 162 vertices, 480 links
  const std::vector<Link> links = links_within(s.x, 1.2 * kSpacing);
  ASSERT_EQ(links.size(), 480u);
  Field height{"height_nm", 1, std::vector<double>(s.x.row(2).begin(), s.x.row(2).end())};
  write_links_vtp(path("links.vtp"), s.x, links, {height});
  const std::string xml = read(path("links.vtp"));
  EXPECT_THAT(xml, StartsWith("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\""));
  EXPECT_EQ(attribute(xml, "NumberOfPoints"), "162");
  EXPECT_EQ(attribute(xml, "NumberOfVerts"), "162");
  EXPECT_EQ(attribute(xml, "NumberOfLines"), "480");
  EXPECT_EQ(attribute(xml, "NumberOfPolys"), "0");
  EXPECT_THAT(xml, HasSubstr("<Verts>"));
  EXPECT_THAT(xml, HasSubstr("<Lines>"));
  EXPECT_THAT(xml, Not(HasSubstr("<Polys>")));
  EXPECT_THAT(xml, Not(HasSubstr("<CellData")));
  EXPECT_THAT(xml, HasSubstr("Name=\"height_nm\""));
  // The degree array: 12 fives and 150 sixes, as the topology.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      xml, m, std::regex("Name=\"degree\"[^>]*NumberOfTuples=\"162\"[^>]*>([^<]*)</DataArray>")));
  std::istringstream values(m[1].str());
  std::vector<int> degree;
  for (int d; values >> d;) degree.push_back(d);
  EXPECT_EQ(degree, s.topology.degree());
  // The last line cell ends at connectivity index 2 x 480 (after the 162 vertex cells'
  // offsets 1..162).
  EXPECT_THAT(xml, HasSubstr("\n          960\n        </DataArray>\n      </Lines>"));
  EXPECT_THAT(xml, HasSubstr("\n          162\n        </DataArray>\n      </Verts>"));
  EXPECT_EQ(files(), std::vector<std::string>{"links.vtp"});
}

TEST_F(NetworkFiles, LinksVtpRejectsBadInput) {
  const Points x = triangular_patch(3, kSpacing);
  const std::vector<Link> links = links_within(x, 1.2 * kSpacing);
  const std::string p = path("links.vtp");
  EXPECT_THAT(error_of([&] {
                write_links_vtp(p, x, links, {{"h", 1, std::vector<double>(8)}});
              }),
              HasSubstr("field 'h' has 8 values, expected 1 x 9 points"));
  EXPECT_THAT(error_of([&] {
                write_links_vtp(p, x, links, {{"degree", 1, std::vector<double>(9)}});
              }),
              HasSubstr("field 'degree' is given twice"));
  EXPECT_THAT(error_of([&] {
                write_links_vtp(p, x, {{0, 9}});
              }),
              HasSubstr("link 0 (0, 9) has a vertex index out of range"));
  EXPECT_TRUE(files().empty());
}

TEST_F(NetworkFiles, VerticesCsvHasHeaderAndOneLinePerPoint) {
  Points x = triangular_patch(2, 1.0 / 3.0);
  x(2, 3) = -1e-300;
  write_vertices_csv(path("v.csv"), x, {{"degree", {1, 2, 3, 4}}, {"label", {0, -1, 7, 8}}});
  const std::string text = read(path("v.csv"));
  std::istringstream lines(text);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "x_nm,y_nm,z_nm,degree,label");
  std::getline(lines, line);
  EXPECT_EQ(line, "0,0,0,1,0");
  for (int v = 1; v < 4; ++v) {
    ASSERT_TRUE(std::getline(lines, line));
    std::vector<std::string> cells = split_csv_line(line);
    ASSERT_EQ(cells.size(), 5u);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(std::stod(cells[k]), x(k, v)) << line;  // exact
  }
  const std::vector<std::string> last = split_csv_line(line);
  EXPECT_EQ(last[2], "-1e-300");  // shortest exact text, not printf's
  EXPECT_EQ(last[3], "4");
  EXPECT_EQ(last[4], "8");
  EXPECT_FALSE(std::getline(lines, line));

  const std::string p = path("w.csv");
  EXPECT_THAT(error_of([&] {
                write_vertices_csv(p, x, {{"degree", {1, 2, 3}}});
              }),
              HasSubstr("column 'degree' has 3 values, expected 4"));
  EXPECT_THAT(error_of([&] {
                write_vertices_csv(p, x, {{"a", {1, 2, 3, 4}}, {"a", {1, 2, 3, 4}}});
              }),
              HasSubstr("column 'a' is given twice"));
  EXPECT_THAT(error_of([&] {
                write_vertices_csv(p, x, {{"x_nm", {1, 2, 3, 4}}});
              }),
              HasSubstr("clashes with a coordinate column"));
  EXPECT_THAT(error_of([&] {
                write_vertices_csv(p, x, {{"a,b", {1, 2, 3, 4}}});
              }),
              HasSubstr("not a plain CSV cell"));
  EXPECT_THAT(error_of([&] {
                write_vertices_csv(p, x, {{"", {1, 2, 3, 4}}});
              }),
              HasSubstr("empty name"));
  x(0, 1) = std::nan("");
  EXPECT_THAT(error_of([&] { write_vertices_csv(p, x, {}); }),
              HasSubstr("vertex 1 has a non-finite coordinate"));
  EXPECT_EQ(files(), std::vector<std::string>{"v.csv"});
}

}  // namespace
}  // namespace erythro::mesh
