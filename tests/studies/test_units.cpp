// Length units of mesh files and the scale check (studies/mesh_units.hpp, docs/cli.md "Mesh units
// and the scale check"): the check's bands on the project's own networks, one cell in every unit
// and format giving the same energy, meshes at the wrong scale refused with the unit to pass,
// and meshes shaped like two published RBC meshes (tRBC-UQ's rbc_lwm_minimum.off and dpdprops'
// rbc_mesh.off) read, relaxed and stretched at their size.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/parameters.hpp"
#include "mesh/generators.hpp"
#include "mesh/io.hpp"
#include "studies/mesh_units.hpp"
#include "studies/network.hpp"

namespace {

namespace fs = std::filesystem;
namespace mesh = erythro::mesh;
namespace studies = erythro::studies;
using nlohmann::json;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using Args = std::vector<std::string>;

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Text that reads back as the same double.
std::string exact(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

double rel_diff(double a, double b) {
  return std::abs(a - b) / std::max(std::abs(b), 1e-300);
}

// The message check_scale throws for (s, p), or "" if it passes.
std::string scale_error(const mesh::Surface& s, const erythro::core::Parameters& p,
                        bool coarse_grained = false, const studies::MeshUnits& u = {}) {
  try {
    studies::check_scale("net", s.topology, s.x, p, coarse_grained, u);
  } catch (const erythro::Error& e) {
    return e.what();
  }
  return "";
}

// ---- the bands, on the project's networks (library level) -------------------------------------

TEST(ScaleCheck, TheProjectsNetworksPass) {
  const erythro::core::Parameters paper = erythro::core::Parameters::tweezers();
  // The paper's network at L0 = 75 nm (global reference): links average 76.8 nm.
  const mesh::Surface net = studies::paper_network();
  EXPECT_NEAR(studies::mean_link_length(net) / 75, 1.024, 0.001);
  EXPECT_EQ(scale_error(net, paper), "");
  // The level-6 icosahedron network before decimation: 0.82 L0.
  const mesh::Surface ico6 = mesh::icosphere(6, mesh::Eq14Surface::sphere().R);
  EXPECT_NEAR(studies::mean_link_length(ico6) / 75, 0.82, 0.01);
  EXPECT_EQ(scale_error(ico6, paper), "");
  // Coarse-grained networks from 642 to 163,842 vertices on the biconcave surface, with the
  // global reference at their own L0 (their area is checked) and with the per-link reference.
  for (int level = 3; level <= 7; ++level) {
    const mesh::Surface sphere = mesh::icosphere(level, mesh::Eq14Surface::sphere().R);
    const double L0 = studies::mean_link_length(sphere);
    const mesh::Surface cell = mesh::map_equal_area(sphere, mesh::Eq14Surface::biconcave());
    erythro::core::Parameters p = paper.coarse_grained(L0);
    EXPECT_EQ(scale_error(cell, p, true), "") << level;
    p.reference = erythro::core::Reference::per_link;
    EXPECT_EQ(scale_error(cell, p, true), "") << level;
    // The mapped network's links still average close to the sphere's.
    EXPECT_NEAR(studies::mean_link_length(cell) / L0, 1, 0.05) << level;
  }
}

TEST(ScaleCheck, BandEdgesOfTheMeanLinkAndTheArea) {
  const erythro::core::Parameters p = erythro::core::Parameters::tweezers();
  mesh::Surface net = studies::sphere_network(4, 2562);  // links of 246 nm: too long
  const double mean = studies::mean_link_length(net);
  // Scaled to 0.665 and 1.505 L0 it is refused; at 0.67 and 1.49 L0 it passes.
  for (const auto& [ratio, ok] :
       {std::pair{0.665, false}, {0.67, true}, {1.0, true}, {1.49, true}, {1.505, false}}) {
    mesh::Surface s = net;
    s.x *= ratio * 75 / mean;
    EXPECT_EQ(scale_error(s, p).empty(), ok) << ratio;
  }
  // A link at Lmax = 237.75 nm is refused even when the mean fits.
  mesh::Surface s = net;
  s.x *= 75 / mean;
  const auto [a, b] = s.topology.links()[0];
  s.x.col(b) = s.x.col(a) + (s.x.col(b) - s.x.col(a)).normalized() * 240.0;
  EXPECT_THAT(scale_error(s, p), AllOf(StartsWith("net: 1 link is at or beyond Lmax = 237.75 nm"),
                                       HasSubstr("link 0 (" + std::to_string(a) + "-" +
                                                 std::to_string(b) + "), is 240 nm"),
                                       HasSubstr("pass --reference per_link")));
  // Per-link reference: 80 to 250 um^2.
  erythro::core::Parameters q = p;
  q.reference = erythro::core::Reference::per_link;
  const double area_um2 = mesh::total_area(net.topology, net.x) * 1e-6;
  for (const auto& [target, ok] :
       {std::pair{79.0, false}, {81.0, true}, {135.0, true}, {249.0, true}, {252.0, false}}) {
    mesh::Surface t = net;
    t.x *= std::sqrt(target / area_um2);
    EXPECT_EQ(scale_error(t, q).empty(), ok) << target;
  }
  // --skip-scale-check passes anything.
  mesh::Surface tiny = net;
  tiny.x *= 1e-3;
  studies::MeshUnits skip;
  skip.skip_scale_check = true;
  EXPECT_EQ(scale_error(tiny, p, false, skip), "");
  EXPECT_EQ(scale_error(tiny, q, false, skip), "");
}

// ---- the program -------------------------------------------------------------------------------

struct Result {
  int status = -1;
  std::string out, err;
};

class Units : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() /
            ("erythro_units_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(root_);
    fs::create_directories(root_ / "work");
  }
  void TearDown() override { fs::remove_all(root_); }

  std::string file(const std::string& name) const { return (root_ / "work" / name).string(); }
  std::set<std::string> work_files() const {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(root_ / "work"))
      names.insert(e.path().filename().string());
    return names;
  }
  Result run(const Args& args) const {
    const fs::path err = root_ / "stderr.txt";
    std::string cmd = shell_quote(ERYTHRO_BINARY);
    for (const auto& a : args) cmd.append(" ").append(shell_quote(a));
    cmd.append(" 2>").append(shell_quote(err.string()));
    Result r;
    FILE* pipe = ::popen(cmd.c_str(), "r");
    if (!pipe) return r;
    char buf[4096];
    for (size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) r.out.append(buf, n);
    const int st = ::pclose(pipe);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    r.err = read_text(err);
    fs::remove(err);
    return r;
  }
  json run_json(const Args& args) const {
    const Result r = run(args);
    EXPECT_EQ(r.status, 0) << "stderr: " << r.err;
    try {
      return json::parse(r.out);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "stdout is not JSON: " << r.out;
      return json::object();
    }
  }
  // Must fail with exit 2 and write nothing (no --out folder either).
  std::string run_refused(const Args& args) const {
    const auto before = work_files();
    const Result r = run(args);
    EXPECT_EQ(r.status, 2) << "stdout: " << r.out << "\nstderr: " << r.err;
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(work_files(), before) << "a refused run left a file behind";
    return r.err;
  }

  // `erythro mesh ARGS --out name`, read back.
  mesh::Surface make(const std::string& name, const Args& args) const {
    Args a = {"mesh", "--out", file(name)};
    a.insert(a.end(), args.begin(), args.end());
    run_json(a);
    return mesh::read_surface(file(name));
  }
  // `s` with its coordinates times `factor`, written as `name` (format by extension).
  std::string write_scaled(const mesh::Surface& s, double factor, const std::string& name) const {
    mesh::Surface t = s;
    t.x *= factor;
    mesh::write_surface(file(name), t);
    return file(name);
  }
  // As the published meshes are written: OFF with 10 decimals.
  std::string write_off_10(const mesh::Surface& s, double factor, const std::string& name) const {
    std::ofstream out(file(name));
    out << "OFF\n" << s.topology.num_vertices() << ' ' << s.topology.num_triangles() << " 0\n";
    char line[128];
    for (int v = 0; v < s.topology.num_vertices(); ++v) {
      std::snprintf(line, sizeof line, "%.10f %.10f %.10f\n", factor * s.x(0, v),
                    factor * s.x(1, v), factor * s.x(2, v));
      out << line;
    }
    for (const auto& t : s.topology.triangles())
      out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
    return file(name);
  }

  fs::path root_;
};

// The same cell (links of 75 nm on a 1 um sphere, and the 642-vertex cell of 134 um^2 with the
// per-link reference) in nm, um and m and in several formats gives the same energy; a
// dimensionless copy scaled to the cell's area too.
TEST_F(Units, EachUnitGivesTheSameEnergy) {
  const mesh::Surface small = make("small.off", {"--level", "4", "--radius", "1000"});
  const mesh::Surface cell = make("cell.off", {"--level", "3"});
  struct Case {
    const mesh::Surface* s;
    Args extra;
  };
  for (const Case& c : {Case{&small, {}}, Case{&cell, {"--reference", "per_link"}}}) {
    const std::string nm = write_scaled(*c.s, 1, "a_nm.vtk");
    Args base = {"energy", nm, "--tweezers-force", "20"};
    base.insert(base.end(), c.extra.begin(), c.extra.end());
    const json ref = run_json(base);
    EXPECT_EQ(ref["mesh_units"], "nm");
    const double area_um2 = ref["area_nm2"].get<double>() * 1e-6;
    const std::pair<std::string, Args> inputs[] = {
        {write_scaled(*c.s, 1e-3, "a_um.obj"), {"--mesh-units", "um"}},
        {write_scaled(*c.s, 1e-9, "a_m.stl"), {"--mesh-units", "m"}},
        {write_scaled(*c.s, 1e-3, "a_um.vtp"), {"--mesh-units", "um"}},
        {write_scaled(*c.s, 1 / 1234.5, "a_none.ply"), {"--scale-to-area", exact(area_um2)}}};
    for (const auto& [path, flags] : inputs) {
      Args a = base;
      a[1] = path;
      a.insert(a.end(), flags.begin(), flags.end());
      const json j = run_json(a);
      EXPECT_LT(rel_diff(j["energy_pN_nm"]["total"].get<double>(),
                         ref["energy_pN_nm"]["total"].get<double>()),
                1e-9)
          << path;
      EXPECT_LT(rel_diff(j["area_nm2"].get<double>(), ref["area_nm2"].get<double>()), 1e-12)
          << path;
      EXPECT_LT(rel_diff(j["force_rms_pN"].get<double>(), ref["force_rms_pN"].get<double>()), 1e-6)
          << path;
      if (flags[0] == "--mesh-units") {
        EXPECT_EQ(j["mesh_units"], flags[1]) << path;
      } else {
        EXPECT_EQ(j.count("mesh_units"), 0u) << path;
      }
    }
  }
}

// A mesh in um read as nm is refused, before anything runs or is written, with the unit to pass.
TEST_F(Units, MicrometreMeshWithoutTheFlagIsRefusedWithTheUnitToPass) {
  const mesh::Surface small = make("small.off", {"--level", "4", "--radius", "1000"});
  const std::string um = write_scaled(small, 1e-3, "small_um.off");
  const std::string expected =
      "erythro: error: " + um +
      ": links average 0.0755 nm against L0 = 75 nm (the global reference expects 50 to 112.5 "
      "nm): a mesh in um? pass --mesh-units um (--skip-scale-check proceeds anyway)\n";
  for (const Args& a : {Args{"energy", um}, Args{"relax", um, "--out", file("o")},
                        Args{"stretch", um, "--out", file("o"), "--quiet"},
                        Args{"md", um, "--out", file("o"), "--quiet"},
                        Args{"md-check", um, "--out", file("o"), "--quiet"}})
    EXPECT_EQ(run_refused(a), expected) << a[0];
  // Read as um when it is in m: the unit is named.
  const std::string m = write_scaled(small, 1e-9, "small_m.off");
  EXPECT_THAT(run_refused({"energy", m, "--mesh-units", "um"}),
              HasSubstr(": links average 7.55e-05 nm against L0 = 75 nm (the global reference "
                        "expects 50 to 112.5 nm): a mesh in m? pass --mesh-units m"));
  // With the per-link reference the area tells.
  const mesh::Surface cell = make("cell.off", {"--level", "3"});
  const std::string cell_um = write_scaled(cell, 1e-3, "cell_um.off");
  EXPECT_EQ(run_refused({"energy", cell_um, "--reference", "per_link"}),
            "erythro: error: " + cell_um +
                ": the cell's area is 0.0001337 um^2, outside the range of red blood cells (80 to "
                "250 um^2) that the per-link reference is checked against: a mesh in um? pass "
                "--mesh-units um (--skip-scale-check proceeds anyway)\n");
  EXPECT_THAT(run_refused({"fig4", "--mesh", cell_um, "--out", file("o"), "--quiet"}),
              HasSubstr(cell_um + ": the cell's area is 0.0001337 um^2"));
  // A reference mesh is checked as well, with the same unit.
  EXPECT_THAT(run_refused({"energy", file("cell.off"), "--reference-mesh", cell_um, "--reference",
                           "per_link"}),
              StartsWith("erythro: error: " + cell_um + ": the cell's area is 0.0001337 um^2"));
  // --skip-scale-check runs it anyway, as the user means it.
  const json j = run_json({"energy", um, "--skip-scale-check"});
  EXPECT_NEAR(j["area_nm2"].get<double>(), 12.5, 0.1);
}

TEST_F(Units, UnitsComeFromTheSceneAndAreRecorded) {
  const mesh::Surface small = make("small.off", {"--level", "4", "--radius", "1000"});
  const std::string um = write_scaled(small, 1e-3, "small_um.off");
  auto scene = [&](const std::string& name, const std::string& network) {
    std::ofstream(file(name)) << "study = \"stretch\"\n[network]\nmesh = \"small_um.off\"\n"
                              << network;
    return file(name);
  };
  const json dry = run_json({"stretch", "--scene", scene("s.toml", "mesh_units = \"um\"\n"),
                             "--out", file("o"), "--dry-run"});
  EXPECT_EQ(dry["mesh_units"], "um");
  // The flag overrides the scene; a scale-to-area replaces the scene's unit.
  EXPECT_EQ(run_json({"stretch", "--scene", file("s.toml"), "--out", file("o"), "--dry-run",
                      "--mesh-units", "nm"})["mesh_units"],
            "nm");
  const json area = run_json({"stretch", "--scene", file("s.toml"), "--out", file("o"), "--dry-run",
                              "--scale-to-area", "12.5"});
  EXPECT_EQ(area["scale_to_area_um2"], 12.5);
  EXPECT_EQ(area.count("mesh_units"), 0u);
  // Bad values name the key and line; unit and area together are refused.
  EXPECT_EQ(
      run_refused({"stretch", "--scene", scene("b.toml", "mesh_units = \"mm\"\n"), "--out",
                   file("o"), "--dry-run"}),
      "erythro: error: " + file("b.toml") + ":4: mesh units must be nm, um or m, not \"mm\"\n");
  EXPECT_THAT(run_refused({"stretch", "--scene",
                           scene("c.toml", "mesh_units = \"um\"\nscale_to_area_um2 = 135\n"),
                           "--out", file("o"), "--dry-run"}),
              HasSubstr("c.toml:5: mesh units and a scale-to-area exclude each other"));
  EXPECT_THAT(run_refused({"energy", um, "--mesh-units", "um", "--scale-to-area", "135"}),
              HasSubstr("--mesh-units and --scale-to-area exclude each other"));
  // A generated network has no file to apply a unit to.
  EXPECT_THAT(run_refused({"stretch", "--level", "3", "--vertices", "500", "--mesh-units", "um",
                           "--out", file("o"), "--dry-run"}),
              HasSubstr("applies to network files, and this run reads none"));
  // The unit is recorded in the settings of the outputs.
  Result r = run({"relax", um, "--mesh-units", "um", "--out", file("r"), "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json::parse(read_text(file("r/summary.json")))["mesh_units"], "um");
  r = run({"md", um, "--mesh-units", "um", "--steps", "10", "--relax", "none", "--out", file("md"),
           "--no-plot", "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json::parse(read_text(file("md/md.json")))["settings"]["mesh_units"], "um");
}

// Meshes shaped like two published 2,562-vertex RBC meshes (made here: the level-4 icosahedron
// network mapped by equal areas onto the Evans-Skalak surface of Eq. 14, written as OFF with 10
// decimals, as they are; links from 0.6 to 1.5 times their mean, the published ones 0.7 to 1.45):
// dpdprops' tests/data/rbc_mesh.off (diameter 9.53, area 201.1, links of 0.305 on average; in
// um: read with --mesh-units um) and tRBC-UQ's inference/model/mesh/rbc_lwm_minimum.off
// (diameter 14.37, area 452.4, links of 0.457; in
// simulation units that tRBC-UQ scales to 135 um^2 on loading: --scale-to-area 135).
TEST_F(Units, PublishedMeshShapesRelaxAndStretchAtTheirSize) {
  const mesh::Surface es = mesh::map_equal_area(mesh::icosphere(4, mesh::Eq14Surface::sphere().R),
                                                mesh::Eq14Surface::biconcave());
  ASSERT_EQ(es.topology.num_vertices(), 2562);
  {
    double shortest = 1e300, longest = 0;
    for (const auto& l : es.topology.links()) {
      const double len = (es.x.col(l[0]) - es.x.col(l[1])).norm();
      shortest = std::min(shortest, len);
      longest = std::max(longest, len);
    }
    const double mean = studies::mean_link_length(es);
    EXPECT_GT(shortest / mean, 0.5);
    EXPECT_LT(longest / mean, 1.6);
  }
  const double R = mesh::Eq14Surface::biconcave().R;  // 3910 nm
  const std::string dpd = write_off_10(es, 4.766 / R, "rbc_mesh.off");
  const std::string lwm = write_off_10(es, 7.185 / R, "rbc_lwm_minimum.off");
  const double dpd_area_um2 = mesh::total_area(es.topology, es.x) * std::pow(4.766 / R, 2);
  EXPECT_NEAR(dpd_area_um2, 198.9, 0.1);  // the published mesh: 201.1
  // Read as nm, each is refused with what to pass.
  EXPECT_THAT(run_refused({"relax", dpd, "--out", file("o")}),
              HasSubstr(": links average 0.3037 nm against L0 = 75 nm (the global reference "
                        "expects 50 to 112.5 nm): a mesh in um? pass --mesh-units um; its area is "
                        "then 198.9 um^2, a red cell's, and its links average 303.7 nm, too long "
                        "for one L0 of 75 nm: add --reference per_link"));
  EXPECT_THAT(run_refused({"relax", lwm, "--mesh-units", "um", "--reference", "per_link", "--out",
                           file("o")}),
              HasSubstr(": the cell's area is 452 um^2, outside the range of red blood cells "
                        "(80 to 250 um^2) that the per-link reference is checked against: pass "
                        "--mesh-units nm, um or m for the file's unit, or --scale-to-area A_um2"));
  struct Case {
    std::string mesh;
    Args units;
    double area_um2, diameter_um;
  };
  const Case cases[] = {{dpd, {"--mesh-units", "um"}, dpd_area_um2, 2 * 4.766},
                        {lwm, {"--scale-to-area", "135"}, 135, 2 * 7.185 * std::sqrt(135 / 452.0)}};
  for (const Case& c : cases) {
    Args relax = {"relax", c.mesh, "--reference", "per_link", "--quiet", "--out", file("relaxed")};
    relax.insert(relax.end(), c.units.begin(), c.units.end());
    const Result r = run(relax);
    ASSERT_EQ(r.status, 0) << r.err;
    const json s = json::parse(read_text(file("relaxed/summary.json")));
    EXPECT_LT(rel_diff(s["area_nm2"].get<double>() * 1e-6, c.area_um2), 0.05) << c.mesh;
    // The coarse network flattens a little as it relaxes (about +8% in diameter).
    EXPECT_LT(rel_diff(s["diameter_um"].get<double>(), c.diameter_um), 0.1) << c.mesh;
    Args stretch = {"stretch", c.mesh, "--reference", "per_link", "--force-max", "40",
                    "--steps", "2",    "--no-plot",   "--quiet",  "--out",       file("stretched")};
    stretch.insert(stretch.end(), c.units.begin(), c.units.end());
    const Result t = run(stretch);
    ASSERT_EQ(t.status, 0) << t.err;
    const json tj = json::parse(read_text(file("stretched/tweezers.json")));
    ASSERT_EQ(tj["steps"].size(), 3u);
    const json& unloaded = tj["steps"][0];
    const json& loaded = tj["steps"][2];
    EXPECT_LT(rel_diff(unloaded["area_nm2"].get<double>() * 1e-6, c.area_um2), 0.05) << c.mesh;
    EXPECT_LT(rel_diff(loaded["area_nm2"].get<double>() * 1e-6, c.area_um2), 0.05) << c.mesh;
    EXPECT_LT(rel_diff(unloaded["axial_um"].get<double>(), c.diameter_um), 0.1) << c.mesh;
    EXPECT_GT(loaded["axial_um"].get<double>(), unloaded["axial_um"].get<double>() + 0.1) << c.mesh;
    fs::remove_all(file("relaxed"));
    fs::remove_all(file("stretched"));
  }
}

// Networks the project writes, read back by the studies: none trips the check.
TEST_F(Units, TheProjectsOwnFilesPassTheCheck) {
  // The paper's network and the level-6 icosahedron network (0.82 L0), global reference.
  make("paper.ply", {"--level", "6", "--delete", "12289"});
  EXPECT_EQ(run_json({"energy", file("paper.ply")})["counts"]["vertices"], 28673);
  make("ico6.stl", {"--level", "6"});
  EXPECT_EQ(run_json({"energy", file("ico6.stl")})["counts"]["vertices"], 40962);
  // A coarse network, coarse-grained by its scene (its area and each link are checked).
  make("cell.vtp", {"--level", "3"});
  std::ofstream(file("cg.toml")) << "study = \"stretch\"\n[network]\nmesh = \"cell.vtp\"\n"
                                    "coarse_grain = true\n[stretch]\nforce_max_pN = 10\nsteps = 1\n"
                                    "plot = false\n";
  const Result r = run({"stretch", "--scene", file("cg.toml"), "--out", file("st"), "--quiet"});
  EXPECT_EQ(r.status, 0) << r.err;
  // Its radial map onto the biconcave surface stretches the rim links beyond Lmax: coarse-grained
  // with one L0 it is refused, naming the link; with the per-link reference it passes.
  make("disc.off", {"--level", "3", "--surface", "biconcave"});
  EXPECT_THAT(run_refused({"energy", file("disc.off"), "--L0", "493"}),
              HasSubstr("116 links are at or beyond Lmax = 1562.81 nm"));
  std::ofstream(file("cg2.toml")) << "study = \"stretch\"\n[network]\nmesh = \"disc.off\"\n"
                                     "coarse_grain = true\n";
  EXPECT_THAT(run_refused({"stretch", "--scene", file("cg2.toml"), "--out", file("o"), "--quiet"}),
              AllOf(HasSubstr("disc.off: "), HasSubstr("at or beyond Lmax"),
                    HasSubstr("too irregular for one L0: pass --reference per_link")));
  EXPECT_EQ(run_json({"energy", file("disc.off"), "--reference", "per_link"})["mesh_units"], "nm");
}

}  // namespace
