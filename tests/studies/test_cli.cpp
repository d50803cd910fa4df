// End-to-end tests of the `erythro` program: each test runs the built binary in its own temp
// folder, parses its JSON output and checks the numbers against values computed here from the
// paper's formulas (Eqs. 2-4, 7, 9, 15, dead loads) and from the mesh files themselves; bad input
// must fail with a non-zero exit, a message naming the problem and no output file.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/energy.hpp"
#include "core/hessian.hpp"
#include "mesh/generators.hpp"
#include "mesh/io.hpp"
#include "mesh/surface.hpp"
#include "studies/network.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::AllOf;
using ::testing::ContainsRegex;
using ::testing::HasSubstr;
using ::testing::Not;
using Args = std::vector<std::string>;

constexpr double kPi = 3.14159265358979323846;
constexpr double kBT = 1.380649e-23 * 300.0 * 1e21;  // pN nm at 300 K
constexpr double kR = 3270.0;                        // Eq. 14 sphere radius (nm)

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

// Shortest text that reads back as the same double.
std::string exact(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

double rel_diff(double a, double b) {
  return std::abs(a - b) / std::max(std::abs(b), 1e-300);
}

struct Result {
  int status = -1;  // exit status, or -1 if the program did not exit normally
  std::string out, err;
};

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() /
            ("erythro_cli_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(root_);
    fs::create_directories(root_ / "work");
  }
  void TearDown() override { fs::remove_all(root_); }

  // A file in the test's work folder (which holds inputs and outputs only).
  std::string file(const std::string& name) const { return (root_ / "work" / name).string(); }
  std::set<std::string> work_files() const {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(root_ / "work"))
      names.insert(e.path().filename().string());
    return names;
  }

  // Runs erythro with `args`; stdout through a pipe, stderr through a file outside work/.
  Result run(const Args& args) const {
    const fs::path err = root_ / "stderr.txt";
    std::string cmd = shell_quote(ERYTHRO_BINARY);
    for (const auto& a : args) cmd.append(" ").append(shell_quote(a));
    cmd.append(" 2>").append(shell_quote(err.string()));
    Result r;
    FILE* pipe = ::popen(cmd.c_str(), "r");
    if (!pipe) {
      ADD_FAILURE() << "popen failed: " << cmd;
      return r;
    }
    char buf[4096];
    for (size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) r.out.append(buf, n);
    const int st = ::pclose(pipe);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    r.err = read_text(err);
    fs::remove(err);
    return r;
  }

  // Runs a command that must succeed and print one JSON object.
  json run_json(const Args& args) const {
    const Result r = run(args);
    EXPECT_EQ(r.status, 0) << "stderr: " << r.err;
    try {
      return json::parse(r.out);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "stdout is not JSON (" << e.what() << "): " << r.out;
      return json::object();
    }
  }

  // Runs a command that must fail; checks nothing was written to stdout or to work/.
  Result run_failing(const Args& args) const {
    const auto before = work_files();
    Result r = run(args);
    EXPECT_NE(r.status, 0) << "stdout: " << r.out;
    EXPECT_NE(r.status, -1) << "the program crashed; stderr: " << r.err;
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(work_files(), before) << "a failed run left a file behind";
    return r;
  }

  // `erythro mesh --level 3` (642 vertices on the R = 3270 nm sphere) written to `name`.
  json make_level3(const std::string& name) const {
    return run_json({"mesh", "--level", "3", "--out", file(name)});
  }

  fs::path root_;
};

// At R = 3270 nm the level-3 links (~540 nm) are beyond the global Lmax = 3.17 * 75 nm, so the
// energy tests use each link's own length as its reference (Lmax_i = 3.17 L_i).
const Args kPerLink = {"--reference", "per_link"};

Args concat(Args a, const Args& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// ---- geometry of the mesh files, computed here -------------------------------------------

double sum_link_lengths(const erythro::mesh::Surface& s) {
  double sum = 0;
  for (const auto& l : s.topology.links()) sum += (s.x.col(l[0]) - s.x.col(l[1])).norm();
  return sum;
}

// Eq. 4 (weighted = false) or Eq. 15 (hinges weighted by A_alpha A_beta / <A_alpha A_beta>):
// sum over hinges of k_bend [1 - cos(theta - theta0)], with the sign rule of Eq. 5.
double bending_energy(const erythro::mesh::Surface& s, double k_bend_kBT, double theta0_deg,
                      bool weighted) {
  const auto& x = s.x;
  std::vector<double> e, w;
  for (const auto& h : s.topology.hinges()) {
    const Eigen::Vector3d xa = x.col(h.a), xb = x.col(h.b), xc = x.col(h.c), xd = x.col(h.d);
    const Eigen::Vector3d Na = (xb - xa).cross(xc - xa), Nb = (xa - xb).cross(xd - xb);
    const Eigen::Vector3d na = Na.normalized(), nb = Nb.normalized();
    const Eigen::Vector3d ca = (xa + xb + xc) / 3, cb = (xa + xb + xd) / 3;
    const double cos_t = na.dot(nb);
    const double sin_t = ((na - nb).dot(ca - cb) >= 0 ? 1 : -1) * na.cross(nb).norm();
    const double t0 = theta0_deg * kPi / 180;
    e.push_back(1 - (cos_t * std::cos(t0) + sin_t * std::sin(t0)));
    w.push_back(0.25 * Na.norm() * Nb.norm());  // A_alpha A_beta
  }
  double mean_w = 0;
  for (double v : w) mean_w += v / w.size();
  double sum = 0;
  for (size_t i = 0; i < e.size(); ++i) sum += e[i] * (weighted ? w[i] / mean_w : 1.0);
  return k_bend_kBT * kBT * sum;
}

void expect_energy_keys(const json& E) {
  std::set<std::string> keys;
  for (const auto& [k, v] : E.items()) keys.insert(k);
  EXPECT_EQ(keys, (std::set<std::string>{"wlc", "plaquette", "bending", "surface", "volume", "load",
                                         "total"}));
  double sum = 0;
  for (const char* k : {"wlc", "plaquette", "bending", "surface", "volume", "load"})
    sum += E.at(k).get<double>();
  EXPECT_LT(rel_diff(E.at("total").get<double>(), sum), 1e-9) << E.dump();
}

// ---- help and usage ----------------------------------------------------------------------

TEST_F(Cli, HelpListsEverySubcommand) {
  const Result r = run({"--help"});
  EXPECT_EQ(r.status, 0);
  for (const char* sub : {"energy", "moduli", "mesh", "demo"}) EXPECT_THAT(r.out, HasSubstr(sub));
  for (const char* sub : {"energy", "moduli", "mesh", "demo"}) {
    const Result s = run({sub, "--help"});
    EXPECT_EQ(s.status, 0) << sub;
    EXPECT_THAT(s.out, HasSubstr("Usage")) << sub;
  }
}

TEST_F(Cli, NoSubcommandFails) {
  const Result r = run_failing({});
  EXPECT_THAT(r.err, HasSubstr("subcommand"));
}

// ---- erythro mesh + erythro energy --------------------------------------------------------

TEST_F(Cli, MeshLevel3CountsAreaVolume) {
  const json m = make_level3("x.off");
  EXPECT_EQ(m.at("out"), file("x.off"));
  EXPECT_EQ(m.at("counts"),
            (json{{"vertices", 642}, {"links", 1920}, {"triangles", 1280}, {"hinges", 1920}}));
  // The inscribed polyhedron is slightly smaller than the sphere.
  const double A = m.at("area_nm2"), V = m.at("volume_nm3");
  EXPECT_LT(A, 4 * kPi * kR * kR);
  EXPECT_GT(A, 0.98 * 4 * kPi * kR * kR);
  EXPECT_LT(V, 4.0 / 3 * kPi * kR * kR * kR);
  EXPECT_GT(V, 0.98 * 4.0 / 3 * kPi * kR * kR * kR);
  // Every vertex lies on the sphere.
  const auto s = erythro::mesh::read_surface(file("x.off"));
  EXPECT_EQ(s.x.cols(), 642);
  for (Eigen::Index v = 0; v < s.x.cols(); ++v) EXPECT_NEAR(s.x.col(v).norm(), kR, 1e-6 * kR);
  EXPECT_LT(rel_diff(A, erythro::mesh::total_area(s.topology, s.x)), 1e-12);
}

TEST_F(Cli, EnergyOfLevel3Sphere) {
  const json m = make_level3("x.off");
  const json j = run_json(concat({"energy", file("x.off")}, kPerLink));
  const json& E = j.at("energy_pN_nm");
  expect_energy_keys(E);

  const double A = j.at("area_nm2"), V = j.at("volume_nm3");
  EXPECT_LT(rel_diff(A, m.at("area_nm2")), 1e-9);
  EXPECT_LT(rel_diff(V, m.at("volume_nm3")), 1e-9);
  EXPECT_LT(rel_diff(A, 4 * kPi * kR * kR), 0.02);
  EXPECT_LT(rel_diff(V, 4.0 / 3 * kPi * kR * kR * kR), 0.02);
  EXPECT_LT(rel_diff(j.at("area_desired_nm2"), A), 1e-12);
  EXPECT_LT(rel_diff(j.at("volume_desired_nm3"), V), 1e-12);

  EXPECT_EQ(j.at("counts"),
            (json{{"vertices", 642}, {"links", 1920}, {"triangles", 1280}, {"hinges", 1920}}));
  const json& h = j.at("degree_histogram");
  EXPECT_EQ(h.size(), 2u) << h.dump();
  EXPECT_NEAR(h.at("5").get<double>(), 12.0 / 642 * 100, 1e-9);
  EXPECT_NEAR(h.at("6").get<double>(), 630.0 / 642 * 100, 1e-9);
  EXPECT_EQ(j.at("mesh"), file("x.off"));

  // The mesh is its own reference: no area or volume energy, no load.
  EXPECT_NEAR(E.at("surface").get<double>(), 0, 1e-12);
  EXPECT_NEAR(E.at("volume").get<double>(), 0, 1e-12);
  EXPECT_EQ(E.at("load").get<double>(), 0);

  // Per-link reference: every link sits at x0 = L0/Lmax = 1/3.17, so with Eq. 9
  // sum_i V_i = kBT Lmax_i/(4p) (3x0^2 - 2x0^3)/(1-x0), and the stress-free C_alpha of Eq. 7
  // (q = 1) gives sum_alpha C_alpha/A_alpha = f(L0) sum_i L_i / 2, f the WLC tension.
  const auto s = erythro::mesh::read_surface(file("x.off"));
  const double sumL = sum_link_lengths(s), x0 = 1 / 3.17, p = 7.5;
  const double wlc = kBT * 3.17 / (4 * p) * (3 * x0 * x0 - 2 * x0 * x0 * x0) / (1 - x0) * sumL;
  const double tension = kBT / p * (0.25 / ((1 - x0) * (1 - x0)) - 0.25 + x0);
  EXPECT_LT(rel_diff(E.at("wlc"), wlc), 1e-9);
  EXPECT_LT(rel_diff(E.at("plaquette"), tension * sumL / 2), 1e-9);
  // Eq. 4 with the tweezers set: k_bend = 200 kBT, theta0 = 1 degree; convex, so theta > 0.
  EXPECT_LT(rel_diff(E.at("bending"), bending_energy(s, 200, 1, false)), 1e-9);
  EXPECT_GT(E.at("bending").get<double>(), 0);
  EXPECT_EQ(j.at("parameters").at("bending"), "eq4");
  EXPECT_EQ(j.at("parameters").at("reference"), "per_link");
}

TEST_F(Cli, SurfaceAndVolumeConstraints) {
  const json m = make_level3("x.off");
  const double A = m.at("area_nm2"), V = m.at("volume_nm3");
  const double Ad = 0.9 * A, Vd = 1.1 * V, L0 = 75;
  const json j = run_json(
      concat({"energy", file("x.off"), "--area", exact(Ad), "--volume", exact(Vd)}, kPerLink));
  EXPECT_EQ(j.at("area_desired_nm2").get<double>(), Ad);
  EXPECT_EQ(j.at("volume_desired_nm3").get<double>(), Vd);
  const json& E = j.at("energy_pN_nm");
  expect_energy_keys(E);
  // Eq. 3 and Eq. 2, k_surface = k_volume = 600.
  EXPECT_LT(rel_diff(E.at("surface"), 600 * (A - Ad) * (A - Ad) * kBT / (2 * L0 * L0 * Ad)), 1e-9);
  EXPECT_LT(rel_diff(E.at("volume"), 600 * (V - Vd) * (V - Vd) * kBT / (2 * L0 * L0 * L0 * Vd)),
            1e-9);
  // The constraints do not touch the other terms.
  const json base = run_json(concat({"energy", file("x.off")}, kPerLink));
  for (const char* k : {"wlc", "plaquette", "bending"})
    EXPECT_EQ(E.at(k), base.at("energy_pN_nm").at(k)) << k;
}

TEST_F(Cli, ScaleBendingZeroSwitchesBendingOff) {
  make_level3("x.off");
  const json base = run_json(concat({"energy", file("x.off")}, kPerLink));
  const json j = run_json(concat({"energy", file("x.off"), "--scale-bending", "0"}, kPerLink));
  const json& E = j.at("energy_pN_nm");
  expect_energy_keys(E);
  EXPECT_EQ(E.at("bending").get<double>(), 0);
  EXPECT_GT(base.at("energy_pN_nm").at("bending").get<double>(), 0);
  for (const char* k : {"wlc", "plaquette"}) EXPECT_EQ(E.at(k), base.at("energy_pN_nm").at(k));
}

TEST_F(Cli, TweezersLoadEnergy) {
  make_level3("x.off");
  const double F = 100;
  const json j = run_json(concat({"energy", file("x.off"), "--tweezers-force", "100"}, kPerLink));
  const json& E = j.at("energy_pN_nm");
  expect_energy_keys(E);
  // +F/n on the 5% of vertices (32 of 642) at largest x, -F/n on the 5% at smallest x; the
  // dead-load energy -sum f.x is then -(F/n)(sum x_top - sum x_bottom) < 0.
  const auto s = erythro::mesh::read_surface(file("x.off"));
  std::vector<double> xs(s.x.row(0).begin(), s.x.row(0).end());
  std::sort(xs.begin(), xs.end());
  const int n = 32;
  double top = 0, bottom = 0;
  for (int i = 0; i < n; ++i) top += xs[xs.size() - 1 - i], bottom += xs[i];
  const double load = -(F / n) * (top - bottom);
  EXPECT_LT(load, 0);
  EXPECT_LT(E.at("load").get<double>(), 0);
  EXPECT_LT(rel_diff(E.at("load"), load), 1e-9);
  // Opposite force, opposite energy.
  const json k = run_json(concat({"energy", file("x.off"), "--tweezers-force", "-100"}, kPerLink));
  EXPECT_LT(rel_diff(k.at("energy_pN_nm").at("load"), -load), 1e-9);
}

TEST_F(Cli, Eq15ChangesBendingOnly) {
  make_level3("x.off");
  const json a = run_json(concat({"energy", file("x.off")}, kPerLink));
  const json b = run_json(concat({"energy", file("x.off"), "--bending", "eq15"}, kPerLink));
  const json &Ea = a.at("energy_pN_nm"), &Eb = b.at("energy_pN_nm");
  expect_energy_keys(Eb);
  EXPECT_EQ(b.at("parameters").at("bending"), "eq15");
  EXPECT_NE(Ea.at("bending").get<double>(), Eb.at("bending").get<double>());
  EXPECT_EQ(Ea.at("wlc"), Eb.at("wlc"));
  EXPECT_EQ(Ea.at("plaquette"), Eb.at("plaquette"));
  const auto s = erythro::mesh::read_surface(file("x.off"));
  EXPECT_LT(rel_diff(Eb.at("bending"), bending_energy(s, 200, 1, true)), 1e-9);
}

TEST_F(Cli, PlyAndOffGiveIdenticalEnergy) {
  const json mo = make_level3("x.off");
  const json mp = make_level3("x.ply");
  EXPECT_EQ(mo.at("area_nm2"), mp.at("area_nm2"));
  json a = run_json(concat({"energy", file("x.off"), "--tweezers-force", "50"}, kPerLink));
  json b = run_json(concat({"energy", file("x.ply"), "--tweezers-force", "50"}, kPerLink));
  EXPECT_EQ(a.at("mesh"), file("x.off"));
  EXPECT_EQ(b.at("mesh"), file("x.ply"));
  a.erase("mesh");
  b.erase("mesh");
  EXPECT_EQ(a, b);
}

TEST_F(Cli, EnergyOutFileHoldsTheSameJson) {
  make_level3("x.off");
  const Result r = run(concat({"energy", file("x.off"), "--out", file("e.json")}, kPerLink));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_text(file("e.json")), r.out);
  EXPECT_EQ(json::parse(read_text(file("e.json"))), json::parse(r.out));
  EXPECT_EQ(work_files(), (std::set<std::string>{"x.off", "e.json"}));  // no temporary left
}

// ---- erythro moduli ------------------------------------------------------------------------

// Closed forms for the triangular WLC network with q = 1, derived here (f the WLC tension):
// mu = sqrt(3)/4 (f'(L0) + 3 f(L0)/L0), K = 2 mu, E = 8 mu/3, nu = 1/3,
// kappa = k_bend cos(theta0) / (2 sqrt 3).
struct Expected {
  double mu, K, E, nu, kappa;
};
Expected closed_form(double p, double k_bend_kBT, double theta0_deg) {
  const double L0 = 75, lmax = 3.17 * L0, x = L0 / lmax;
  const double f = kBT / p * (0.25 / ((1 - x) * (1 - x)) - 0.25 + x);
  const double df = kBT / (p * lmax) * (0.5 / std::pow(1 - x, 3) + 1);
  const double mu = std::sqrt(3.0) / 4 * (df + 3 * f / L0) * 1000;  // pN/nm -> uN/m
  // About the flat patch, k_bend [1 - cos(theta - theta0)] has curvature k_bend cos(theta0).
  const double k = k_bend_kBT * kBT * 1e-21 * std::cos(theta0_deg * kPi / 180);  // J
  return {mu, 2 * mu, 8 * mu / 3, 1.0 / 3, k / (2 * std::sqrt(3.0))};
}

void expect_moduli(const json& j, const Expected& want, const Expected& paper) {
  const std::pair<const char*, double Expected::*> rows[] = {{"mu_uN_per_m", &Expected::mu},
                                                             {"K_uN_per_m", &Expected::K},
                                                             {"E_uN_per_m", &Expected::E},
                                                             {"nu", &Expected::nu},
                                                             {"kappa_J", &Expected::kappa}};
  for (const auto& [key, field] : rows) {
    const double measured = j.at(key).at("measured"), closed = j.at(key).at("closed_form");
    EXPECT_LT(rel_diff(measured, closed), 1e-6) << key;
    EXPECT_LT(rel_diff(measured, want.*field), 1e-6) << key;
    EXPECT_LT(rel_diff(measured, paper.*field), key == std::string("nu") ? 1e-6 : 0.02) << key;
  }
  for (const char* key : {"kappa_c_J", "kappa_g_J"})
    EXPECT_LT(rel_diff(j.at(key).at("measured"), j.at(key).at("closed_form")), 1e-6) << key;
}

TEST_F(Cli, ModuliTweezersSet) {
  const json j = run_json({"moduli", "--json"});
  expect_moduli(j, closed_form(7.5, 200, 1), {8.3, 16.6, 22.1, 1.0 / 3, 2.4e-19});
}

TEST_F(Cli, ModuliDeflationSet) {
  const json j = run_json({"moduli", "--preset", "deflation", "--json"});
  expect_moduli(j, closed_form(5.625, 69, 0), {11, 22, 29, 1.0 / 3, 8.3e-20});
  // The preset is the tweezers set with p, k_bend and theta0 replaced.
  EXPECT_EQ(run_json({"moduli", "--p", "5.625", "--k-bend", "69", "--theta0", "0", "--json"}), j);
}

TEST_F(Cli, ModuliTable) {
  const Result r = run({"moduli"});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, AllOf(HasSubstr("mu"), HasSubstr("closed form"), HasSubstr("kappa"),
                           HasSubstr("8.30")));
}

// ---- erythro demo --------------------------------------------------------------------------

TEST_F(Cli, DemoWritesReportAndNetwork) {
  const std::string out = file("demo");
  const Result r = run({"demo", "--out", out});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, AllOf(HasSubstr(out + "/demo.json"), HasSubstr(out + "/network.ply"),
                           HasSubstr(out + "/network.vtp")));

  const json d = json::parse(read_text(out + "/demo.json"));
  EXPECT_EQ(d.at("network").at("counts").at("vertices"), 28673);
  double percent = 0;
  for (const auto& [k, v] : d.at("network").at("degree_histogram").items())
    percent += v.get<double>();
  EXPECT_NEAR(percent, 100, 1e-9);
  for (const char* key : {"energy_eq4", "energy_eq15"}) {
    const json& e = d.at(key);
    expect_energy_keys(e.at("energy_pN_nm"));
    EXPECT_EQ(e.at("counts").at("vertices"), 28673) << key;
    EXPECT_LT(rel_diff(e.at("area_nm2"), 4 * kPi * kR * kR), 0.01) << key;
    EXPECT_NEAR(e.at("energy_pN_nm").at("surface").get<double>(), 0, 1e-9) << key;
    EXPECT_NEAR(e.at("energy_pN_nm").at("volume").get<double>(), 0, 1e-9) << key;
  }
  EXPECT_EQ(d.at("energy_eq4").at("energy_pN_nm").at("wlc"),
            d.at("energy_eq15").at("energy_pN_nm").at("wlc"));
  EXPECT_NE(d.at("energy_eq4").at("energy_pN_nm").at("bending"),
            d.at("energy_eq15").at("energy_pN_nm").at("bending"));
  EXPECT_LT(rel_diff(d.at("moduli").at("mu_uN_per_m").at("measured"), 8.3), 0.02);

  const auto s = erythro::mesh::read_surface(out + "/network.ply");
  EXPECT_EQ(s.x.cols(), 28673);
  EXPECT_LT(rel_diff(erythro::mesh::total_area(s.topology, s.x), d.at("energy_eq4").at("area_nm2")),
            1e-12);
  const std::string vtp = read_text(out + "/network.vtp");
  EXPECT_THAT(vtp,
              AllOf(HasSubstr("\"degree\""), HasSubstr("\"force_pN\""), HasSubstr("\"area_nm2\"")));
}

TEST_F(Cli, DemoOutIsAFile) {
  std::ofstream(file("taken")) << "x";
  const Result r = run_failing({"demo", "--out", file("taken")});
  EXPECT_EQ(r.status, 2) << r.err;  // a user error, not an internal one
  EXPECT_THAT(r.err, AllOf(HasSubstr("output folder"), HasSubstr(file("taken"))));
}

// ---- bad input -----------------------------------------------------------------------------

TEST_F(Cli, MissingMeshFile) {
  const Result r = run_failing({"energy", file("nope.off"), "--out", file("e.json")});
  EXPECT_THAT(r.err, AllOf(HasSubstr("erythro: error"), HasSubstr(file("nope.off"))));
}

TEST_F(Cli, TruncatedOff) {
  make_level3("x.off");
  // Header (2 lines) and the first 10 of 642 vertices.
  std::ifstream in(file("x.off"));
  std::ofstream cut(file("cut.off"));
  std::string line;
  for (int i = 0; i < 12 && std::getline(in, line); ++i) cut << line << '\n';
  cut.close();
  const Result r = run_failing({"energy", file("cut.off"), "--out", file("e.json")});
  EXPECT_THAT(r.err, AllOf(HasSubstr(file("cut.off") + ":"), ContainsRegex("off:[0-9]+:"),
                           HasSubstr("10 of 642 vertices")));
}

TEST_F(Cli, OpenMeshTetrahedronMissingAFace) {
  std::ofstream(file("open.off")) << "OFF\n4 3 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
                                     "3 0 2 1\n3 0 1 3\n3 0 3 2\n";
  const Result r = run_failing({"energy", file("open.off"), "--out", file("e.json")});
  EXPECT_THAT(r.err, AllOf(HasSubstr(file("open.off")), HasSubstr("closed surface")));
}

TEST_F(Cli, OpenMeshOctahedronMissingAFace) {
  std::ofstream(file("open.off")) << "OFF\n6 7 0\n1 0 0\n-1 0 0\n0 1 0\n0 -1 0\n0 0 1\n0 0 -1\n"
                                     "3 0 2 4\n3 2 1 4\n3 1 3 4\n3 3 0 4\n"
                                     "3 2 0 5\n3 1 2 5\n3 3 1 5\n";
  const Result r = run_failing({"energy", file("open.off"), "--out", file("e.json")});
  EXPECT_THAT(r.err, AllOf(HasSubstr(file("open.off")), HasSubstr("open"), HasSubstr("edge")));
}

TEST_F(Cli, NegativePersistenceLength) {
  make_level3("x.off");
  const Result r = run_failing({"energy", file("x.off"), "--p", "-1", "--out", file("e.json")});
  EXPECT_THAT(r.err, AllOf(HasSubstr("parameter p"), HasSubstr("-1"), HasSubstr("out of range")));
  EXPECT_THAT(run_failing({"moduli", "--p", "-1"}).err, HasSubstr("parameter p"));
}

TEST_F(Cli, LmaxRatioBelowOne) {
  make_level3("x.off");
  const Result r =
      run_failing({"energy", file("x.off"), "--lmax-ratio", "0.5", "--out", file("e.json")});
  EXPECT_THAT(r.err, AllOf(HasSubstr("lmax_ratio"), HasSubstr("0.5"), HasSubstr("out of range")));
}

TEST_F(Cli, ZeroPlaquetteExponent) {
  make_level3("x.off");
  const Result r = run_failing({"energy", file("x.off"), "--q", "0", "--out", file("e.json")});
  EXPECT_THAT(r.err, AllOf(HasSubstr("parameter q"), HasSubstr("out of range")));
}

TEST_F(Cli, UnknownFlag) {
  make_level3("x.off");
  const Result r = run_failing({"energy", file("x.off"), "--bogus", "--out", file("e.json")});
  EXPECT_THAT(r.err, HasSubstr("--bogus"));
}

TEST_F(Cli, MistypedValue) {
  make_level3("x.off");
  const Result r = run_failing({"energy", file("x.off"), "--p", "abc", "--out", file("e.json")});
  EXPECT_THAT(r.err, AllOf(HasSubstr("--p"), HasSubstr("abc")));
}

TEST_F(Cli, UnknownBendingModel) {
  make_level3("x.off");
  const Result r =
      run_failing({"energy", file("x.off"), "--bending", "eq5", "--out", file("e.json")});
  EXPECT_THAT(r.err, AllOf(HasSubstr("--bending"), HasSubstr("eq5")));
}

TEST_F(Cli, NegativeThreads) {
  make_level3("x.off");
  const Result r =
      run_failing({"energy", file("x.off"), "--threads", "-3", "--out", file("e.json")});
  EXPECT_THAT(r.err, HasSubstr("--threads"));
}

TEST_F(Cli, MeshLevelOutOfRange) {
  const Result r = run_failing({"mesh", "--level", "12", "--out", file("x.off")});
  EXPECT_THAT(r.err, AllOf(HasSubstr("--level"), HasSubstr("12")));
}

TEST_F(Cli, MeshNegativeRadius) {
  const Result r =
      run_failing({"mesh", "--surface", "sphere", "--radius", "-5", "--out", file("x.off")});
  EXPECT_THAT(r.err, AllOf(HasSubstr("--radius"), HasSubstr("-5"), HasSubstr("out of range")));
}

TEST_F(Cli, LinksBeyondLmax) {
  run_json({"mesh", "--level", "1", "--radius", "100000", "--out", file("big.off")});
  const Result r = run_failing({"energy", file("big.off"), "--out", file("e.json")});
  EXPECT_THAT(r.err, AllOf(HasSubstr("Lmax"), HasSubstr("237.75"),
                           ContainsRegex("link [0-9]+ \\([0-9]+-[0-9]+\\)")));
}

TEST_F(Cli, OverflowingParametersAreNamedAsSuch) {
  make_level3("x.off");
  // The scale check would refuse the network first (its links average 493 nm, not 1e300).
  const Result r = run_failing(
      {"energy", file("x.off"), "--L0", "1e300", "--skip-scale-check", "--out", file("e.json")});
  EXPECT_THAT(r.err, AllOf(HasSubstr("not finite"), HasSubstr("parameters")));
}

TEST_F(Cli, UnwritableOutFilePrintsNothing) {
  make_level3("x.off");
  const Result r =
      run_failing(concat({"energy", file("x.off"), "--out", file("no/such/dir/e.json")}, kPerLink));
  EXPECT_THAT(r.err, HasSubstr(file("no/such/dir/e.json")));
}

// Every kind of bad mesh file, given to every command that reads one: exit 2, a message naming
// the file (and the line, for syntax), nothing written: the --out folder is not even created.
TEST_F(Cli, BadMeshFilesFailEveryCommandBeforeWritingAnything) {
  run_json({"mesh", "--level", "2", "--out", file("base.off")});  // 162 vertices, 320 faces
  std::vector<std::string> lines;
  {
    std::istringstream in(read_text(file("base.off")));
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  ASSERT_EQ(lines[1], "162 320 480");
  const int first_vertex = 2, first_face = 2 + 162;  // line indices from 0
  auto first_token_replaced = [&](std::vector<std::string> l, int line, const std::string& by) {
    l[line] = by + l[line].substr(l[line].find(' '));
    return l;
  };
  struct Case {
    std::string name;
    std::vector<std::string> lines;
    std::string message;  // after "<file>"
  };
  std::vector<Case> cases;
  cases.push_back({"malformed", first_token_replaced(lines, first_vertex + 4, "1.5abc"),
                   ":7: coordinate '1.5abc' is not a number"});
  cases.push_back({"nan", first_token_replaced(lines, first_vertex + 4, "nan"),
                   ":7: coordinate 'nan' is not a finite number"});
  cases.push_back({"truncated",
                   std::vector<std::string>(lines.begin(), lines.begin() + first_vertex + 10),
                   ":12: file ends after 10 of 162 vertices"});
  {
    std::vector<std::string> l(lines.begin(), lines.end() - 1);  // the last face dropped
    l[1] = "162 319 480";
    cases.push_back({"open", l, "the surface is open"});
  }
  {
    // A fin: a new vertex and a third triangle on the first face's first edge.
    std::vector<std::string> l = lines;
    std::istringstream f(l[first_face]);
    int n, a, b;
    f >> n >> a >> b;
    l[1] = "163 321 480";
    l.insert(l.begin() + first_face, "0 0 9000");
    l.push_back("3 " + std::to_string(a) + " " + std::to_string(b) + " 162");
    cases.push_back({"non_manifold", l, "(non-manifold)"});
  }
  {
    std::vector<std::string> l = lines;
    std::istringstream f(l[first_face + 7]);
    int n, a, b, c;
    f >> n >> a >> b >> c;
    l[first_face + 7] =
        "3 " + std::to_string(b) + " " + std::to_string(a) + " " + std::to_string(c);
    cases.push_back({"inconsistent", l, "the orientation is inconsistent"});
  }
  {
    // Vertex 0 pushed through the centre to 1.5 radii on the far side.
    std::vector<std::string> l = lines;
    std::istringstream f(l[first_vertex]);
    double x, y, z;
    f >> x >> y >> z;
    l[first_vertex] = exact(-1.5 * x) + " " + exact(-1.5 * y) + " " + exact(-1.5 * z);
    cases.push_back({"self_intersecting", l, "the surface is self-intersecting"});
  }
  for (const Case& c : cases) {
    const std::string mesh = file(c.name + ".off");
    {
      std::ofstream out(mesh);
      for (const std::string& l : c.lines) out << l << '\n';
    }
    const Args commands[] = {{"energy", mesh, "--out", file("o.json")},
                             {"relax", mesh, "--out", file("o"), "--quiet"},
                             {"stretch", mesh, "--out", file("o"), "--quiet"},
                             {"md", mesh, "--out", file("o"), "--quiet"}};
    for (const Args& args : commands) {
      const Result r = run_failing(args);
      EXPECT_EQ(r.status, 2) << c.name << " " << args[0] << ": " << r.err;
      EXPECT_THAT(r.err, AllOf(HasSubstr("erythro: error: " + mesh), HasSubstr(c.message)))
          << c.name << " " << args[0];
    }
  }
}

}  // namespace

TEST_F(Cli, SphereBendingJsonConvergesToTheShapeFactor) {
  const json j = run_json({"sphere-bending", "--min-level", "2", "--max-level", "5", "--json"});
  ASSERT_EQ(j.size(), 4u);
  double prev = 1;
  for (const auto& row : j) {
    const double err = std::abs(
        row.at("energy_pN_nm").get<double>() / row.at("predicted_pN_nm").get<double>() - 1);
    EXPECT_LT(err, prev / 3.5);  // second order in the link length
    prev = err;
    // 8 pi kappa = 4 pi k_bend / sqrt(3) with k_bend = 200 kBT.
    EXPECT_NEAR(row.at("eight_pi_kappa_pN_nm").get<double>(),
                4 * M_PI * 200 * 4.141947 / std::sqrt(3.0), 1e-3);
  }
}

TEST_F(Cli, SphereBendingRejectsAnEmptyRangeAndNonPositiveKBend) {
  EXPECT_THAT(run_failing({"sphere-bending", "--min-level", "5", "--max-level", "3"}).err,
              HasSubstr("exceeds --max-level"));
  EXPECT_THAT(run_failing({"sphere-bending", "--k-bend", "0"}).err, HasSubstr("must be positive"));
}

TEST_F(Cli, ModuliRejectsFlagsThatDoNotEnterTheModuli) {
  EXPECT_THAT(run_failing({"moduli", "--area", "5"}).err, HasSubstr("--area"));
  EXPECT_THAT(run_failing({"moduli", "--bending", "eq15"}).err, HasSubstr("--bending"));
}

// ---- erythro relax and erythro fig4 ----

TEST_F(Cli, RelaxConvergesAndWritesTheShapeAndSummary) {
  make_level3("sphere.ply");
  // Links of ~540 nm: the global reference L0 = 540 nm keeps them in the WLC's range.
  const Args scene = {"--L0", "540", "--tweezers-force", "10", "--quiet"};
  // The default stop: every reported number's error estimate below 1e-4, at a verified minimum.
  Args newton = {"relax", file("sphere.ply"), "--out", file("newton")};
  newton.insert(newton.end(), scene.begin(), scene.end());
  const Result r = run(newton);
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"relaxed.ply", "relaxed.vtp", "summary.json"})
    EXPECT_TRUE(fs::exists(file(std::string("newton/") + f))) << f;
  const json s = json::parse(read_text(file("newton/summary.json")));
  EXPECT_EQ(s["stop_reason"], "accuracy");
  EXPECT_EQ(s["minimum"], "verified");
  EXPECT_GT(s["lowest_eigenvalue_pN_per_nm"].get<double>(), 0);
  EXPECT_EQ(s["stopping"]["accuracy"], 1e-4);
  for (const char* k :
       {"iterations", "wall_s", "area_nm2", "volume_nm3", "diameter_um", "thickness_um",
        "energy_pN_nm", "diameter_um_err", "thickness_um_err", "area_nm2_err", "decrement_kBT"})
    EXPECT_TRUE(s.contains(k)) << k;
  // The load stretches the cell along x: its diameter exceeds the sphere's 6.54 um. How much
  // has no closed form here: 10 pN on this soft network (p = 7.5 nm with L0 = 540 nm: mu = 1.15
  // uN/m) is far from linear; Composition.* checks the linear response, and the three solvers'
  // agreement below is this test's number.
  EXPECT_GT(s["diameter_um"].get<double>(), 6.6);
  // Newton to a tight residual: the reference the default run's estimates are checked against.
  Args tight = {"relax", file("sphere.ply"), "--out", file("tight"), "--residual", "1e-9"};
  tight.insert(tight.end(), scene.begin(), scene.end());
  ASSERT_EQ(run(tight).status, 0);
  const json t = json::parse(read_text(file("tight/summary.json")));
  EXPECT_EQ(t["stop_reason"], "residual");
  EXPECT_LE(t["residual_rms_pN"].get<double>(), 1e-9);
  EXPECT_EQ(t["stopping"]["accuracy"], 0.0);  // a residual alone replaces the accuracy rule
  for (const char* q : {"diameter_um", "thickness_um"}) {
    const double err = s[q].get<double>() - t[q].get<double>();
    const double est = s[std::string(q) + "_err"].get<double>();
    EXPECT_LE(std::abs(err), 1e-4 * t[q].get<double>()) << q;
    EXPECT_LE(std::abs(est), 1e-4 * t[q].get<double>()) << q;
    // The estimate is the next Newton correction: it predicts the error, sign and size. Not
    // for the thickness here: the cell is axisymmetric about the load, so its thinnest
    // direction is set by the mesh's facets, and at errors of 1e-6 that choice, not the state,
    // moves it (tests/studies/test_certified.cpp checks every estimate on a disc).
    if (std::string(q) == "diameter_um") {
      EXPECT_LE(std::abs(err + est), 0.5 * std::abs(err) + 1e-9)
          << q << ": error " << err << ", estimate " << est;
    }
  }
  // L-BFGS from the same start reaches the same minimum.
  // 3e-6 pN: above its rounding floor here (about 1.4e-6 pN). Its first stop is a saddle, left
  // along the negative mode; the tenfold tighter residual after it ends on rounding, and the
  // state, within the residual asked for, is certified all the same.
  Args lbfgs = {"relax", file("sphere.ply"), "--out", file("lbfgs"), "--solver",
                "lbfgs", "--residual",       "3e-6"};
  lbfgs.insert(lbfgs.end(), scene.begin(), scene.end());
  ASSERT_EQ(run(lbfgs).status, 0);
  const json l = json::parse(read_text(file("lbfgs/summary.json")));
  EXPECT_EQ(l["minimum"], "verified");
  EXPECT_NEAR(l["energy_pN_nm"]["total"].get<double>() / t["energy_pN_nm"]["total"].get<double>(),
              1.0, 1e-9);
  // So does FIRE, damped MD with the CGMD mass and time step (linear convergence, against
  // Newton's 10 iterations): ~16,000 steps to 1e-5 pN end on the same saddle as L-BFGS; after
  // the escape the tenfold tighter residual takes ~150,000 more (the budget is per run).
  Args fire = {"relax", file("sphere.ply"), "--out", file("fire"),       "--solver",
               "fire",  "--residual",       "1e-5",  "--max-iterations", "300000"};
  fire.insert(fire.end(), scene.begin(), scene.end());
  ASSERT_EQ(run(fire).status, 0);
  const json f = json::parse(read_text(file("fire/summary.json")));
  EXPECT_EQ(f["solver"], "fire");
  EXPECT_EQ(f["minimum"], "verified");
  EXPECT_NEAR(f["energy_pN_nm"]["total"].get<double>() / t["energy_pN_nm"]["total"].get<double>(),
              1.0, 1e-7);  // 0.006 pN nm: the soft modes left at 1e-5 pN
}

TEST_F(Cli, RelaxRejectsAnUnknownSolverAndAnInfeasibleStart) {
  make_level3("sphere.ply");
  const Result a = run_failing({"relax", file("sphere.ply"), "--out", file("o"), "--solver", "cg"});
  EXPECT_NE(a.err.find("--solver"), std::string::npos) << a.err;
  // With L0 = 75 nm the 540 nm links are beyond Lmax: the message names a link.
  const Result b = run_failing({"relax", file("sphere.ply"), "--out", file("o")});
  EXPECT_NE(b.err.find("Lmax"), std::string::npos) << b.err;
}

TEST_F(Cli, RelaxThatDoesNotConvergeSaysSoAndExitsFour) {
  make_level3("sphere.ply");
  const Result r = run({"relax", file("sphere.ply"), "--out", file("o"), "--L0", "540",
                        "--tweezers-force", "10", "--max-iterations", "1", "--quiet"});
  EXPECT_EQ(r.status, 4) << r.err;
  const json s = json::parse(read_text(file("o/summary.json")));
  EXPECT_EQ(s["stop_reason"], "max_iterations");
  EXPECT_EQ(s["converged"], false);
}

// Pure bending (both in-plane terms off): nothing holds the junctions apart along the surface,
// the run cannot end at a minimum, and the message says why and what to do.
TEST_F(Cli, RelaxWithoutInplaneTermsSaysWhyAndWhatToDo) {
  run_json({"mesh", "--level", "2", "--surface", "biconcave", "--out", file("bc.ply")});
  const Args common = {"--preset", "deflation", "--reference", "per_link", "--quiet"};
  Args off = {"relax", file("bc.ply"), "--out", file("o"), "--scale-inplane", "0"};
  off.insert(off.end(), common.begin(), common.end());
  const Result r = run(off);
  EXPECT_EQ(r.status, 4) << r.err;
  EXPECT_THAT(r.err, HasSubstr("With both in-plane terms off"));
  EXPECT_THAT(r.err, HasSubstr("--scale-inplane 0.01"));
  // With the paper's 1% kept, the same relaxation ends at a verified minimum.
  Args kept = {"relax", file("bc.ply"), "--out", file("p"), "--scale-inplane", "0.01"};
  kept.insert(kept.end(), common.begin(), common.end());
  const Result ok = run(kept);
  EXPECT_EQ(ok.status, 0) << ok.err;
  EXPECT_THAT(ok.err, Not(HasSubstr("in-plane terms off")));
}

TEST_F(Cli, Fig4ReportsBothBendingModels) {
  const Result r =
      run({"fig4", "--level", "3", "--vertices", "560", "--out", file("f4"), "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(read_text(file("f4/fig4.json")));
  EXPECT_NEAR(j["analytic"]["diameter_um"].get<double>(), 7.82, 1e-9);
  EXPECT_NEAR(j["analytic"]["center_thickness_um"].get<double>(), 0.81, 1e-3);
  // The start lies on the analytic surface (to the chord error of its plaquettes).
  EXPECT_LT(j["start"]["distance_max_nm"].get<double>(), 1e-6);
  // Eq. 14's volume in closed form: V = 4 pi R^3 int_0^1 rho sqrt(1 - rho^2) (c0 + c1 rho^2 +
  // c2 rho^4) drho = 2 pi R^3 (2 c0/3 + 4 c1/15 + 16 c2/105), with the half-thickness
  // coefficients of Evans & Skalak's shape (R = 3.91 um, c0 = 0.1035805, c1 = 1.001279,
  // c2 = -0.561381).
  const double R = 3.91;
  const double V =
      2 * kPi * R * R * R * (2 * 0.1035805 / 3 + 4 * 1.001279 / 15 - 16 * 0.561381 / 105);
  EXPECT_NEAR(j["analytic"]["volume_um3"].get<double>() / V, 1.0, 1e-9);
  // 560 junctions on the 3.27 um sphere: links of ~540 nm, so L0 is coarse-grained to them.
  EXPECT_TRUE(j["network"]["coarse_grained"].get<bool>());
  EXPECT_NEAR(j["network"]["L0_nm"].get<double>(), j["network"]["mean_link_nm"].get<double>(),
              1e-9);
  // The start: the same construction here (the level-3 network decimated to 560, mapped by
  // equal areas), a polyhedron inscribed in Eq. 14, 1.6% short of its volume. The constraints
  // (Eqs. 2-3, targets the start's own) hold its area and volume through the relaxation: at
  // k_surface = k_volume = 600 the membrane's tension changes them by about 1e-4.
  const erythro::mesh::Surface start = erythro::mesh::map_equal_area(
      erythro::studies::sphere_network(3, 560, 1), erythro::mesh::Eq14Surface::biconcave());
  const double A0 = erythro::mesh::total_area(start.topology, start.x);
  const double V0 = erythro::mesh::enclosed_volume(start.topology, start.x);
  EXPECT_NEAR(V0 * 1e-9 / V, 0.984, 0.005);
  for (const char* m : {"eq4", "eq15"}) {
    EXPECT_EQ(j[m]["stop_reason"], "accuracy") << m;
    EXPECT_EQ(j[m]["minimum"], "verified") << m;
    EXPECT_NEAR(j[m]["area_nm2"].get<double>() / A0, 1.0, 1e-3) << m;
    EXPECT_NEAR(j[m]["volume_nm3"].get<double>() / V0, 1.0, 1e-3) << m;
    // Where the relaxed shape lies has no independent expectation: at k_bend = 200 kBT the
    // discrete Eq. 1 has two minima here, the biconcave one and a thick one without a dimple
    // (docs/validation.md, "Paper Fig. 4"), and this coarse network ends in the thick one
    // (centre 2.1 um against Eq. 14's 0.81) with both bending models.
    EXPECT_GT(j[m]["distance_max_nm"].get<double>(), 0.0) << m;
  }
  EXPECT_TRUE(j["eq4_vs_eq15"].contains("max_vertex_distance_nm"));
}

TEST_F(Cli, StretchWritesOneRowPerLoadStepAndStretchesAlongX) {
  make_level3("sphere.ply");
  const std::string mills =
      std::string(ERYTHRO_SOURCE_DIR) + "/studies/data/mills2004_tweezers.csv";
  // p = 5 nm: a network stiff enough that 20 pN stretches it by a few micrometres.
  const Result r = run({"stretch",      file("sphere.ply"),
                        "--out",        file("st"),
                        "--L0",         "540",
                        "--p",          "5",
                        "--steps",      "4",
                        "--force-max",  "20",
                        "--snapshots",  "20",
                        "--quiet",      "--no-plot",
                        "--experiment", mills,
                        "--residual",   "1e-8"});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string csv = read_text(file("st/tweezers.csv"));
  std::istringstream lines(csv);
  std::string header, row;
  std::getline(lines, header);
  EXPECT_EQ(header,
            "step,force_pN,axial_um,axial_um_err,transverse_um,transverse_um_err,energy_pN_nm,"
            "energy_pN_nm_err,residual_rms_pN,residual_max_pN,iterations,wall_s,stop_reason,"
            "minimum,lowest_eigenvalue_pN_per_nm");
  std::vector<double> axial, transverse;
  while (std::getline(lines, row)) {
    std::vector<std::string> f;
    std::stringstream ss(row);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    ASSERT_EQ(f.size(), 15u) << row;
    axial.push_back(std::stod(f[2]));
    transverse.push_back(std::stod(f[4]));
    // Each step: converged on the residual given (it replaces the accuracy rule), a verified
    // minimum whose diameters' error estimates are tiny at 1e-8 pN: 1e-6 of the value, a hundred
    // times below the default accuracy (up to 4e-8 measured; the sanitizer build, with other
    // floating-point code, reaches 4e-8 where the Release build stays below 1e-8).
    EXPECT_LE(std::abs(std::stod(f[3])), 1e-6 * axial.back()) << row;
    EXPECT_LE(std::abs(std::stod(f[5])), 1e-6 * transverse.back()) << row;
    EXPECT_EQ(f[12], "residual") << row;
    EXPECT_EQ(f[13], "verified") << row;
    EXPECT_GT(std::stod(f[14]), 0) << row;
  }
  ASSERT_EQ(axial.size(), 5u);  // F = 0, 5, 10, 15, 20
  // Unloaded: about the sphere of R = 3.27 um (relaxed, a little larger); loaded: longer along x,
  // thinner across. At these loads (strains of 10-40% on a soft network) the response is far
  // from linear, so its size has no closed form (Composition.* checks the ramp's linear response
  // against the elastic shell); the exact identity below checks the energy instead.
  EXPECT_NEAR(axial[0], 6.54, 0.1);
  EXPECT_NEAR(transverse[0], 6.54, 0.1);
  for (size_t k = 1; k < axial.size(); ++k) EXPECT_GT(axial[k], axial[k - 1]) << k;
  EXPECT_LT(transverse[4], transverse[0]);
  EXPECT_TRUE(fs::exists(file("st/stretch_20pN.vtp")));
  const json j = json::parse(read_text(file("st/tweezers.json")));
  ASSERT_EQ(j["steps"].size(), 5u);
  EXPECT_NEAR(j["steps"][4]["force_pN"].get<double>(), 20.0, 1e-12);
  // The equilibrium energy E*(F) = min_x [E(x) - F u . x] (u the unit loads) has dE*/dF =
  // -u . x*(F) (the envelope theorem), and u . x* = -E_load / F from each step's load term. So
  // E*(20) - E*(10) = -int_10^20 u . x* dF, by Simpson's rule on F = 10, 15, 20 (error h^5/90
  // times the fourth derivative: about 1e-5 of the change here). It fails if the reported
  // energy, the loads the solver saw and the shape are not one equilibrium.
  auto step_energy = [&](int k, const char* term) {
    return j["steps"][k]["energy_pN_nm"][term].get<double>();
  };
  auto bead = [&](int k) {
    return -step_energy(k, "load") / j["steps"][k]["force_pN"].get<double>();
  };
  const double change = step_energy(4, "total") - step_energy(2, "total");
  const double simpson = -10.0 / 6 * (bead(2) + 4 * bead(3) + bead(4));
  EXPECT_NEAR(change / simpson, 1.0, 1e-4) << change << " vs " << simpson;
  // u . x is the loaded sets' mean x apart; the axial diameter, their extremes apart, exceeds it
  // by less than the depth of the two caps (each 10% of the sphere's 6.54 um diameter).
  for (int k = 1; k <= 4; ++k) {
    EXPECT_GT(axial[k] * 1e3, bead(k)) << k;
    EXPECT_LT(axial[k] * 1e3 - bead(k), 2 * 654.0) << k;
  }
  // The experiment's points inside 0-20 pN: 0, 16.5 and 19.7 pN.
  EXPECT_EQ(j["experiment"]["compared_points"], 3);
  const std::string e = read_text(file("st/experiment.csv"));
  EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 4) << e;
  EXPECT_NE(e.find("16.5,9.2,0.82,"), std::string::npos) << e;
}

TEST_F(Cli, StretchRejectsABadExperimentFileBeforeComputing) {
  make_level3("sphere.ply");
  std::ofstream(file("bad.csv")) << "force_pN,axial_um\n1,2\n";
  const Result r = run_failing({"stretch", file("sphere.ply"), "--out", file("st"), "--L0", "540",
                                "--experiment", file("bad.csv")});
  EXPECT_NE(r.err.find("bad.csv:1: the header has no column 'axial_err_um'"), std::string::npos)
      << r.err;
}

// ---- scenes, the default network, Fig. 7 and deflation ------------------------------------

// A small generated network for the study commands: the level-3 icosahedron network (642) with
// 142 vertices deleted, coarse-grained to its own link length.
const char* kSmallNetwork = "[network]\nlevel = 3\nvertices = 500\nseed = 2\n";

bool have_matplotlib() {
  return std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") == 0;
}

TEST_F(Cli, StretchSceneComparesBendingModelsOnTheDefaultNetwork) {
  std::ofstream(file("fig7.toml"))
      << "study = \"stretch\"\n"
      << kSmallNetwork << "shape = \"biconcave\"\n"
      << "[parameters]\npreset = \"tweezers\"\n"
      << "[stretch]\nforce_max_pN = 40\nsteps = 2\nsnapshots_pN = [40]\n"
         "bending_models = [\"eq4\", \"eq15\"]\nresidual_pN = 1e-5\nplot = false\n";
  const Result r = run({"stretch", "--scene", file("fig7.toml"), "--out", file("f7"), "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"f7/eq4/tweezers.csv", "f7/eq15/tweezers.csv", "f7/eq4/stretch_40pN.vtp",
                        "f7/sections.csv", "f7/bending_comparison.json"})
    EXPECT_TRUE(fs::exists(file(f))) << f;
  const json eq4 = json::parse(read_text(file("f7/eq4/tweezers.json")));
  const json eq15 = json::parse(read_text(file("f7/eq15/tweezers.json")));
  // The network is generated, so the reference defaults to per_link (stress-free on the
  // biconcave start); it is not the paper's size, so the parameters are coarse-grained.
  EXPECT_EQ(eq4["parameters"]["reference"], "per_link");
  EXPECT_EQ(eq4["parameters"]["bending"], "eq4");
  EXPECT_EQ(eq15["parameters"]["bending"], "eq15");
  EXPECT_TRUE(eq4["coarse_grained"].get<bool>());
  EXPECT_EQ(eq4["vertices"], 500);
  // The start is the biconcave Eq. 14 disc of diameter 7.82 um, relaxed at F = 0. Its relaxed
  // size has no closed form (bending reshapes the rim of this coarse network; the paper's Fig. 4
  // b), hence only a range; the ramp's linear response is checked against the elastic shell in
  // Composition.*, and the two models' agreement below is the paper's Fig. 7 claim.
  const double d0 = eq4["steps"][0]["axial_um"].get<double>();
  EXPECT_GT(d0, 7.0);
  EXPECT_LT(d0, 8.2);
  const json cmp = json::parse(read_text(file("f7/bending_comparison.json")));
  ASSERT_EQ(cmp["comparison"].size(), 1u);
  const json& c = cmp["comparison"][0];
  EXPECT_EQ(c["force_pN"].get<double>(), 40.0);
  // Different models, different shapes, but (the paper's Fig. 7) only slightly: the diameters
  // agree to a few percent.
  EXPECT_GT(c["max_vertex_distance_nm"].get<double>(), 0.0);
  EXPECT_LT(std::abs(c["axial_diff_um"].get<double>()), 0.05 * c["eq4"]["axial_um"].get<double>());
  EXPECT_LT(std::abs(c["transverse_diff_um"].get<double>()),
            0.05 * c["eq4"]["transverse_um"].get<double>());
  // Three planes per model in the sections.
  const std::string sec = read_text(file("f7/sections.csv"));
  for (const char* key : {"eq4,40,xy,", "eq4,40,xz,", "eq4,40,yz,", "eq15,40,xy,"})
    EXPECT_THAT(sec, HasSubstr(key));
}

TEST_F(Cli, StretchFlagsOverrideTheSceneAndPlotsWhenMatplotlibIsThere) {
  std::ofstream(file("s.toml")) << "study = \"stretch\"\n"
                                << kSmallNetwork
                                << "[stretch]\nforce_max_pN = 30\nsteps = 5\nsnapshots_pN = [30]\n";
  const Result r =
      run({"stretch", "--scene", file("s.toml"), "--out", file("s"), "--steps", "1", "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(read_text(file("s/tweezers.json")));
  ASSERT_EQ(j["steps"].size(), 2u);  // --steps 1 over the scene's 5: F = 0 and 30
  EXPECT_EQ(j["steps"][1]["force_pN"].get<double>(), 30.0);
  if (have_matplotlib()) {
    EXPECT_TRUE(fs::exists(file("s/tweezers.png")));
    EXPECT_TRUE(fs::exists(file("s/sections.png")));
  }
}

TEST_F(Cli, SceneErrorsNameTheFileAndLine) {
  auto scene = [&](const std::string& name, const std::string& text) {
    std::ofstream(file(name)) << text;
    return file(name);
  };
  struct Case {
    std::string text, message;
  };
  const Case cases[] = {
      {"study = \"stretch\"\n[stretch]\nforce_max = 3\n",
       "bad.toml:3: unknown key 'stretch.force_max'"},
      {"study = \"stretch\"\n[netwrk]\nlevel = 3\n", "bad.toml:3: unknown key 'netwrk.level'"},
      {"study = \"stretch\"\n[stretch]\nsteps = \"ten\"\n",
       "bad.toml:3: 'stretch.steps' must be an integer"},
      {"study = \"deflate\"\n", "bad.toml:1: this scene is for study 'deflate', not 'stretch'"},
      {"[stretch]\nsteps = 3\n", "the scene names no study"},
      {"study = \"stretch\"\n[stretch\n", "bad.toml:2:"},
      {"study = \"stretch\"\n[parameters]\nk_bend = -1\n", "k_bend = -1 is out of range"},
      {"study = \"stretch\"\n[parameters]\nbending = \"eq5\"\n",
       "parameters.bending must be eq4 or eq15, not \"eq5\""},
      {"study = \"stretch\"\n[network]\nshape = \"cube\"\n", "network.shape must be"},
      {"study = \"stretch\"\n[stretch]\nexperiment = \"missing.csv\"\n", "missing.csv"},
      // Non-ASCII bytes are refused before toml++ 3.3.0 sees them (it has undefined behaviour on
      // some, found by fuzz/fuzz_scene.cpp): here U+00A7 where whitespace may stand.
      {"study = \"stretch\"\n[stretch]\nsteps =\xc2\xa7 3\n",
       "bad.toml:3:8: a non-ASCII character (byte 0xC2)"},
  };
  for (const Case& c : cases) {
    const Result r =
        run_failing({"stretch", "--scene", scene("bad.toml", c.text), "--out", file("never")});
    EXPECT_EQ(r.status, 2) << c.text;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.text;
    fs::remove(file("bad.toml"));
  }
  const Result d = run_failing({"deflate", "--scene",
                                scene("bad.toml",
                                      "study = \"deflate\"\n"
                                      "[deflate]\nk_bend = [1]\n"),
                                "--out", file("never")});
  EXPECT_THAT(d.err, HasSubstr("bad.toml:3: unknown key 'deflate.k_bend'"));
}

// A mistyped key names itself, its file and line, and the key meant if one is close; a value of
// the wrong type or out of range names its key and line. Each for every study command; nothing is
// written.
TEST_F(Cli, SceneKeysAndValuesAreNamedWithTheirLine) {
  struct Case {
    std::string command, text, message;
  };
  const Case cases[] = {
      // Mistyped keys, with the suggestion.
      {"stretch", "study = \"stretch\"\n[stretch]\nforce_max = 3\n",
       "bad.toml:3: unknown key 'stretch.force_max'; did you mean 'stretch.force_max_pN'?"},
      {"stretch", "study = \"stretch\"\n[netwrk]\nlevel = 3\n",
       "bad.toml:3: unknown key 'netwrk.level'; did you mean 'network.level'?"},
      {"stretch", "study = \"stretch\"\n[parameters]\nk_bnd = 3\n",
       "bad.toml:3: unknown key 'parameters.k_bnd'; did you mean 'parameters.k_bend'?"},
      {"md", "study = \"md\"\n[md]\ntemperature = 300\n",
       "bad.toml:3: unknown key 'md.temperature'; did you mean 'md.temperature_K'?"},
      {"deflate", "study = \"deflate\"\n\n[deflate]\nstep = 3\n",
       "bad.toml:4: unknown key 'deflate.step'; did you mean 'deflate.steps'?"},
      // ... and none where nothing is close.
      {"stretch", "study = \"stretch\"\ncolour = \"red\"\n",
       "bad.toml:2: unknown key 'colour' (docs/studies.md lists the keys of each study)"},
      // Values of the wrong type.
      {"stretch", "study = \"stretch\"\n[stretch]\nforce_max_pN = \"200\"\n",
       "bad.toml:3: 'stretch.force_max_pN' must be a number"},
      {"md", "study = \"md\"\n[md]\nsteps = 1.5\n", "bad.toml:3: 'md.steps' must be an integer"},
      {"deflate", "study = \"deflate\"\n[deflate]\nk_bend_kBT = 69\n",
       "bad.toml:3: 'deflate.k_bend_kBT' must be an array of numbers"},
      // Values out of range.
      {"stretch", "study = \"stretch\"\n[stretch]\n\nforce_max_pN = -5\n",
       "bad.toml:4: stretch.force_max_pN must be positive"},
      {"stretch", "study = \"stretch\"\n[parameters]\np = 7.5\nk_bend = -1\n",
       "bad.toml:4: parameter k_bend = -1 is out of range"},
      {"stretch", "study = \"stretch\"\n[network]\nlevel = 12\n",
       "bad.toml:3: network.level must be 1 to 8, not 12"},
      {"md", "study = \"md\"\n[md]\nomega_dt = 0.5\n",
       "bad.toml:3: md.omega_dt must be in (0, 0.3]"},
      {"md", "study = \"md\"\n[parameters]\nlmax_ratio = 0.9\n",
       "bad.toml:3: parameter lmax_ratio = 0.9 is out of range"},
      {"deflate", "study = \"deflate\"\n[deflate]\nsteps = 0\n",
       "bad.toml:3: deflate.steps must be in [1, 10000], not 0"},
      {"deflate", "study = \"deflate\"\n[parameters]\nhardening_onset = 5\n",
       "bad.toml:3: parameter hardening_onset = 5 is out of range"},
  };
  for (const Case& c : cases) {
    std::ofstream(file("bad.toml")) << c.text;
    const Result r = run_failing({c.command, "--scene", file("bad.toml"), "--out", file("never")});
    EXPECT_EQ(r.status, 2) << c.text;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.text;
    fs::remove(file("bad.toml"));
  }
}

TEST_F(Cli, EveryShippedSceneResolves) {
  const fs::path dir = fs::path(ERYTHRO_SOURCE_DIR) / "studies" / "scenes";
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".toml") continue;
    const std::string text = read_text(e.path());
    std::string study = "stretch";
    // A sweep scene names its study too ([sweep] study = ...): "sweep" is looked for last.
    for (const char* name : {"deflate", "generate", "md", "md-check", "calibrate", "sweep"})
      if (text.find("study = \"" + std::string(name) + "\"") != std::string::npos) study = name;
    // A sweep runs in the Python module's driver, which sanitizer builds do not have.
    if (study == "sweep" &&
        !fs::exists(fs::path(ERYTHRO_BINARY).parent_path() / "python" / "erythro" / "sweep.py"))
      continue;
    Args args = {study, "--scene", e.path().string(), "--out", file("x"), "--dry-run"};
    // A re-liquefaction scene takes its network from --mesh.
    if (text.find("from = \"mesh\"") != std::string::npos) {
      if (!fs::exists(file("m.ply"))) make_level3("m.ply");
      args.insert(args.end(), {"--mesh", file("m.ply")});
    }
    const Result r = run(args);
    ASSERT_EQ(r.status, 0) << e.path() << ": " << r.err;
    const json j = json::parse(r.out);
    EXPECT_EQ(j["study"], study);
    if ((study == "stretch" || study == "calibrate") &&
        text.find("experiment") != std::string::npos) {
      EXPECT_EQ(j["experiment_points"], 13) << e.path();  // Mills et al. 2004
    }
    if (study == "calibrate") EXPECT_EQ(j["heldout_points"], 13) << e.path();  // Suresh 2005
    ++n;
  }
  EXPECT_GE(n, 4);
  EXPECT_FALSE(fs::exists(file("x")));  // a dry run writes nothing
}

// The deflation set's shear modulus from closed forms (p = 0.075 L0, L0 = 75 nm, Lmax = 3.17 L0;
// coarse-graining keeps it): mu = (sqrt 3 / 4)(3 V'(L0)/L0 + V''(L0)) with the WLC's
// V' = kBT/p [1/(4 (1 - x)^2) - 1/4 + x], V'' = kBT/(p Lmax) [1/(2 (1 - x)^3) + 1], x = 1/3.17:
// 11.07 uN/m, in pN/nm.
double deflation_mu_pN_per_nm() {
  const double p = 0.075 * 75, lmax = 3.17 * 75, x = 1 / 3.17;
  const double tension = kBT / p * (0.25 / ((1 - x) * (1 - x)) - 0.25 + x);
  const double stiffness = kBT / (p * lmax) * (0.5 / std::pow(1 - x, 3) + 1);
  return std::sqrt(3.0) / 4 * (3 * tension / 75 + stiffness);
}

// Eq. 17, lambda = kappa / (mu A), from closed forms: kappa = k_bend / (2 sqrt 3) (theta0 = 0),
// A = 134.1 um^2, the sphere's area.
double lambda_eq17(double k_bend_kBT) {
  const double kappa = k_bend_kBT * kBT / (2 * std::sqrt(3.0));  // pN nm
  return kappa / (deflation_mu_pN_per_nm() * 134.1e6);
}

TEST_F(Cli, DeflateReachesTheTargetVolumeAndClassifiesEveryState) {
  std::ofstream(file("d.toml"))
      << "study = \"deflate\"\n"
      << kSmallNetwork
      << "[deflate]\nk_bend_kBT = [69]\ninplane_scaled_k_bend_kBT = []\nsteps = 3\n"
         "eigenvalues = 2\ncontinuation_points = 0\nplot = false\n";
  const Result r = run({"deflate", "--scene", file("d.toml"), "--out", file("d"), "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(read_text(file("d/deflation.json")));
  // The sphere is scaled to the paper's 134.1 um^2 and deflated to 65% of its volume.
  EXPECT_NEAR(j["sphere"]["area_um2"].get<double>(), 134.1, 1e-9);
  ASSERT_EQ(j["cases"].size(), 1u);
  const json& c = j["cases"][0];
  EXPECT_EQ(c["k_bend_kBT"].get<double>(), 69.0);
  EXPECT_EQ(c["inplane_scale"].get<double>(), 1.0);
  // The class of this small, fast run has no independent expectation: the paper's criterion
  // (Eq. 17, lambda = 5.6e-5 far below lambda_d ~ 1e-3) makes the cup the ground state with the
  // sphere as reference, but a 500-junction sphere deflated in 3 steps need not reach it (it
  // ends a thick discocyte, 5.5 um at the rim, on both branches). The branch logic that
  // decides it is tested with the deflation study's rework; here only that a deflated sphere is
  // one of the two axisymmetric classes, not "other".
  EXPECT_THAT(c["shape"].get<std::string>(), ::testing::AnyOf("discocyte", "stomatocyte"));
  for (const char* k : {"energy_pN_nm", "reduced_volume", "max_diameter_um", "max_thickness_um",
                        "center_thickness_um", "lambda_eq17", "branches"})
    EXPECT_TRUE(c.contains(k)) << k;
  expect_energy_keys(c["energy_pN_nm"]);
  // Reduced volume of a sphere deflated to 65%: 0.65 (the constraints are penalties, so
  // within a percent).
  EXPECT_NEAR(c["reduced_volume"].get<double>(), 0.65, 0.01);
  EXPECT_NEAR(deflation_mu_pN_per_nm() * 1e3, 11.07, 0.005);
  EXPECT_NEAR(c["lambda_eq17"].get<double>() / lambda_eq17(69), 1.0, 1e-5);
  // Both branches: the deflation path and the biconcave start, each with its eigenvalues.
  ASSERT_GE(c["branches"].size(), 2u);
  EXPECT_EQ(c["branches"][0]["branch"], "deflation");
  EXPECT_EQ(c["branches"][1]["branch"], "biconcave_start");
  for (const auto& b : c["branches"]) {
    EXPECT_EQ(b["lowest_eigenvalues_pN_per_nm"].size(), 2u);
    EXPECT_TRUE(b.contains("stable"));
  }
  EXPECT_TRUE(fs::exists(file("d/sections.csv")));
}

TEST_F(Cli, LinkLawFlagsAndSceneKeys) {
  auto mu = [&](const Args& extra) {
    return run_json(concat({"moduli", "--json"}, extra))["mu_uN_per_m"]["measured"].get<double>();
  };
  const double wlc = mu({});
  // Hardening from L_h = L0 leaves the small-strain moduli those of the WLC; FENE's unset k is
  // matched to the WLC's shear modulus; a FENE of twice that k is twice as stiff.
  EXPECT_NEAR(mu({"--link-law", "wlc_hardening"}) / wlc, 1.0, 1e-6);
  EXPECT_NEAR(mu({"--link-law", "fene"}) / wlc, 1.0, 1e-6);
  // FENE's shear modulus is linear in k: twice the matched k, twice the WLC's. The matched k
  // from closed forms (tests/core/test_link_laws.cpp derives it): 3 V'/L0 + V'' equal, with FENE's
  // V' = k L0/(1 - x^2), V'' = k (1 + x^2)/(1 - x^2)^2 at x = 1/3.17, p = 7.5 nm, L0 = 75 nm.
  const double x = 1 / 3.17, lmax = 3.17 * 75;
  const double wlc_t = kBT / 7.5 * (0.25 / ((1 - x) * (1 - x)) - 0.25 + x);
  const double wlc_s = kBT / (7.5 * lmax) * (0.5 / std::pow(1 - x, 3) + 1);
  const double k =
      (3 * wlc_t / 75 + wlc_s) / (3 / (1 - x * x) + (1 + x * x) / ((1 - x * x) * (1 - x * x)));
  EXPECT_NEAR(mu({"--link-law", "fene", "--fene-k", exact(2 * k)}) / wlc, 2.0, 1e-6);
  // A tabulated law needs its table; a bad table names its file and line.
  const Result r = run_failing({"moduli", "--link-law", "tabulated"});
  EXPECT_THAT(r.err, HasSubstr("--link-table"));
  std::ofstream(file("t.csv")) << "extension_nm,force_pN\n0,0\n10,x\n";
  const Result t =
      run_failing({"moduli", "--link-law", "tabulated", "--link-table", file("t.csv")});
  EXPECT_THAT(t.err, HasSubstr("t.csv:3"));
  // In a scene: the law by name, checked.
  std::ofstream(file("s.toml")) << "study = \"stretch\"\n[parameters]\nlink_law = \"fen\"\n";
  const Result s = run_failing({"stretch", "--scene", file("s.toml"), "--out", file("never")});
  EXPECT_THAT(s.err,
              HasSubstr("parameters.link_law must be wlc, fene, wlc_hardening or tabulated"));
  std::ofstream(file("h.toml")) << "study = \"stretch\"\n[parameters]\nlink_law = "
                                   "\"wlc_hardening\"\nhardening_beta = 30\n";
  const json d = json::parse(
      run({"stretch", "--scene", file("h.toml"), "--out", file("never"), "--dry-run"}).out);
  EXPECT_EQ(d["parameters"]["link_law"], "wlc_hardening");
  EXPECT_EQ(d["parameters"]["hardening"]["beta"].get<double>(), 30.0);
}

// A liquefied network at test size: the paper's Fig. 2 a recipe on 449 particles (level 3,
// 193 of 642 deleted) at the paper's density, then a Stillinger-Weber network from it.
TEST_F(Cli, GenerateWritesTheNetworkItsStatisticsAndCachesIt) {
  ::setenv("ERYTHRO_CACHE_DIR", (root_ / "cache").c_str(), 1);
  const double r1 = 3270 * std::sqrt(449 / 28673.0);
  std::ofstream(file("small.toml"))
      << "study = \"generate\"\nname = \"small\"\n"
      << "[start]\nfrom = \"icosahedron\"\nicosahedron_level = 3\ndelete = 193\n"
      << "[surface]\nshape = \"sphere\"\nradius_start_nm = " << exact(r1 * 3.98 / 3.27)
      << "\nradius_end_nm = " << exact(r1) << "\n"
      << "[schedule]\ntransform_steps = 2000\nkT_start = 0.8\nkT_step = 0.4\nstage_steps = 1000\n"
         "equilibrate_steps = 2000\n"
      << "[statistics]\nplot = false\npaper_degree_percent = [0, 0, 0, 0, 6.2, 31.7, 61.1]\n";
  const Result r = run({"generate", "--scene", file("small.toml"), "--out", file("g")});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("cached as"));
  EXPECT_THAT(r.out, HasSubstr("449 vertices"));
  for (const char* f : {"network.ply", "network.off", "network.vtp", "links.vtp", "vertices.csv",
                        "rdf.csv", "log.csv", "stats.json"})
    EXPECT_TRUE(fs::exists(file(std::string("g/") + f))) << f;
  const json j = json::parse(read_text(file("g/stats.json")));
  EXPECT_EQ(j["vertices"], 449);
  double total = 0, d6 = 0;
  for (const auto& [d, pct] : j["degree_histogram"].items()) total += pct.get<double>();
  EXPECT_NEAR(total, 100, 1e-9);
  d6 = j["triangulation_degree_histogram"].value("6", 0.0);
  EXPECT_GT(d6, 60);  // a Lennard-Jones inherent structure is close-packed
  // On the final sphere: the triangulated area is the sphere's, less the chord deficit.
  EXPECT_NEAR(j["area_um2"].get<double>() / (4 * kPi * r1 * r1 * 1e-6), 1, 0.03);
  EXPECT_LT(j["analytic"]["max_vertex_distance_nm"].get<double>(), 1e-3);
  EXPECT_NEAR(j["link_length_mean_nm"].get<double>(), 75, 5);
  EXPECT_TRUE(j.contains("max_difference_pp"));
  const erythro::mesh::Surface net = erythro::mesh::read_surface(file("g/network.ply"));
  EXPECT_EQ(net.topology.num_vertices(), 449);

  // A second scene starts from the first one's network: read from the cache, not regenerated.
  std::ofstream(file("sw.toml"))
      << "study = \"generate\"\nname = \"sw\"\n"
      << "[start]\nfrom = \"network\"\nnetwork = \"small.toml\"\ndelete = 67\nseed = 2\n"
      << "[liquid]\npotential = \"stillinger_weber\"\nsw_theta0_deg = 90\nsw_lambda = 50\n"
      << "[surface]\nshape = \"sphere\"\nradius_start_nm = " << exact(r1)
      << "\nradius_end_nm = " << exact(r1) << "\n"
      << "[schedule]\ntransform_steps = 0\ndetect_melting = false\nkT_start = 0.3\n"
         "equilibrate_steps = 2000\ndt_tau = 0.003\n[statistics]\nplot = false\n";
  const Result s = run({"generate", "--scene", file("sw.toml"), "--out", file("s")});
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_THAT(s.err, HasSubstr("from the cache"));
  const json k = json::parse(read_text(file("s/stats.json")));
  EXPECT_EQ(k["vertices"], 382);
  EXPECT_LT(k["mean_degree"].get<double>(), 5.0);  // the angular term opens the network
  ::unsetenv("ERYTHRO_CACHE_DIR");
}

TEST_F(Cli, GenerateSceneErrorsNameTheKey) {
  struct Case {
    std::string text, message;
  };
  const Case cases[] = {
      {"study = \"generate\"\n[schedule]\nkT_begin = 1\n",
       "bad.toml:3: unknown key 'schedule.kT_begin'"},
      {"study = \"generate\"\n[liquid]\npotential = \"water\"\n",
       "bad.toml:3: liquid.potential: unknown value 'water'"},
      {"study = \"generate\"\n[surface]\nshape = \"torus\"\n",
       "bad.toml:3: surface.shape: unknown value 'torus' (sphere, morph, mesh)"},
      {"study = \"generate\"\n[start]\nfrom = \"network\"\n", "needs start.network"},
      {"study = \"generate\"\n[schedule]\ndt_tau = 0.5\n", "schedule.dt_tau must be in (0, 0.1)"},
  };
  for (const Case& c : cases) {
    std::ofstream(file("bad.toml")) << c.text;
    const Result r = run_failing({"generate", "--scene", file("bad.toml"), "--out", file("never")});
    EXPECT_EQ(r.status, 2) << c.text;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.text;
    fs::remove(file("bad.toml"));
  }
}

// ---- erythro md and md-check (CGMD) ----------------------------------------------------------

// A 500-vertex network on the biconcave surface (coarse-grained parameters) under 20 pN.
const Args kSmallMd = {"md",        "--level",
                       "3",         "--vertices",
                       "500",       "--shape",
                       "biconcave", "--tweezers-force",
                       "20",        "--relax",
                       "loaded",    "--sample-every",
                       "50",        "--checkpoint-every",
                       "100",       "--no-plot",
                       "--quiet"};

TEST_F(Cli, MdSamplesTheThermostattedRunAndResumesItBitForBit) {
  const Result a = run(concat(kSmallMd, {"--out", file("a"), "--steps", "400"}));
  ASSERT_EQ(a.status, 0) << a.err;
  const std::string csv = read_text(file("a/md.csv"));
  EXPECT_THAT(csv, ::testing::StartsWith("step,time_ns,temperature_K,energy_pN_nm,kinetic_pN_nm,"
                                         "total_pN_nm,residual_rms_pN,axial_um,transverse_um\n"));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 9);  // steps 0, 50, ..., 400
  const json j = json::parse(read_text(file("a/md.json")));
  EXPECT_EQ(j["steps"], 400);
  EXPECT_TRUE(j["completed"]);
  const double mass = 1e7 * 1.66053906660e-6;  // 1e7 Da in pN ns^2/nm
  EXPECT_NEAR(j["mass_pN_ns2_per_nm"].get<double>(), mass, 1e-9);
  EXPECT_EQ(j["degrees_of_freedom"], 3 * 500 - 3);
  // Started at 300 K exactly, held near it by the thermostat.
  const double T = j["averages"]["temperature_K"]["mean"].get<double>();
  EXPECT_GT(T, 200);
  EXPECT_LT(T, 400);
  EXPECT_THAT(csv, HasSubstr("\n0,0,300,"));
  for (const char* f : {"md.csv", "md.json", "final.ply", "mean.ply", "md.checkpoint"})
    EXPECT_TRUE(fs::exists(file("a/") + f)) << f;

  // The same run in two parts: the second continues from the checkpoint of the first. With
  // the averaging window fixed (by default it is the second half of --steps), the mean shape is
  // the same too.
  const Args window = {"--equilibration", "100"};
  const Result a2 = run(concat(concat(kSmallMd, window), {"--out", file("a2"), "--steps", "400"}));
  ASSERT_EQ(a2.status, 0) << a2.err;
  const Result b1 = run(concat(concat(kSmallMd, window), {"--out", file("b"), "--steps", "200"}));
  ASSERT_EQ(b1.status, 0) << b1.err;
  const Result b2 =
      run(concat(concat(kSmallMd, window), {"--out", file("b"), "--steps", "400", "--resume"}));
  ASSERT_EQ(b2.status, 0) << b2.err;
  EXPECT_EQ(read_text(file("b/md.csv")), csv);
  EXPECT_EQ(read_text(file("b/final.ply")), read_text(file("a/final.ply")));
  EXPECT_EQ(read_text(file("b/mean.ply")), read_text(file("a2/mean.ply")));
  EXPECT_EQ(json::parse(read_text(file("b/md.json")))["averages"]["mean_shape"]["from_step"], 100);

  // Resuming with other settings is refused by name.
  const Result c = run(concat(
      kSmallMd, {"--out", file("b"), "--steps", "600", "--resume", "--thermostat-steps", "200"}));
  EXPECT_EQ(c.status, 2);
  EXPECT_THAT(c.err, AllOf(HasSubstr("md.checkpoint"), HasSubstr("'thermostat_steps' differs")));

  // The time step rule, dt = 0.1 / omega_max with omega_max^2 = lambda_max / m (docs/model.md),
  // against the largest eigenvalue of the exact Hessian at the start, found here by a dense
  // eigensolver (the program uses Lanczos). Unrelaxed (--relax none), the start is the generated
  // network itself, rebuilt here as studies::run_md_study builds it: per-link reference,
  // coarse-grained (the loads do not enter the Hessian).
  Args unrelaxed = kSmallMd;
  const auto relax = std::find(unrelaxed.begin(), unrelaxed.end(), "--relax");
  ASSERT_NE(relax, unrelaxed.end());
  *(relax + 1) = "none";
  const Result d = run(concat(unrelaxed, {"--out", file("dt"), "--steps", "10"}));
  ASSERT_EQ(d.status, 0) << d.err;
  erythro::studies::NetworkSpec spec;
  spec.level = 3;
  spec.vertices = 500;
  spec.shape = "biconcave";
  erythro::core::Parameters p = erythro::core::Parameters::tweezers();
  p.reference = erythro::core::Reference::per_link;
  const erythro::studies::StartNetwork start = erythro::studies::make_network(spec, p.L0_nm);
  ASSERT_TRUE(start.coarse_grain);
  p = p.coarse_grained(start.mean_link_nm);
  const erythro::core::Energy energy(start.surface.topology, p, start.reference);
  erythro::core::Hessian H;
  ASSERT_TRUE(energy.hessian(start.surface.x, H));
  // Power iteration: the Rayleigh quotient's error falls as (lambda_i / lambda_max)^(2k),
  // weighted by lambda_max - lambda_i, so near-degenerate top modes cost nothing.
  Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(H.sparse.rows(), 1.0, 2.0);
  double lambda_max = 0;
  for (int k = 0; k < 3000; ++k) {
    const Eigen::VectorXd Hv = H.apply(v);
    lambda_max = v.dot(Hv) / v.dot(v);
    v = Hv / Hv.norm();
  }
  const json dj = json::parse(read_text(file("dt/md.json")));
  EXPECT_NEAR(dj["dt_ns"].get<double>() / (0.1 / std::sqrt(lambda_max / mass)), 1.0, 1e-4);
}

// The data rows of a CSV text, split at commas.
std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream lines(text);
  std::string line;
  std::getline(lines, line);  // header
  while (std::getline(lines, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    rows.push_back(f);
  }
  return rows;
}

// Runs `args` in the background, sends `signal` once `ready()` holds (polled every 20 ms, at
// most a minute), and returns the exit status. The run cannot get ahead of the signal: its
// stderr is a pipe of one page that the test has filled but for `room` bytes and does not read
// until the signal is sent, so the program blocks in its progress output (one line per load step
// without --quiet) once it has written `room` bytes, wherever that falls, instead of racing on to
// the end of its ramp while the test looks. `room` must hold what it writes until `ready()`.
int run_interrupted(const Args& args, const std::function<bool()>& ready, int signal,
                    size_t room = 4096) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return -1;
  ::fcntl(fds[1], F_SETPIPE_SZ, 4096);  // the smallest pipe: one page
  const long capacity = ::fcntl(fds[1], F_GETPIPE_SZ);
  if (capacity > static_cast<long>(room)) {
    const std::string filler(capacity - room, '.');
    if (::write(fds[1], filler.data(), filler.size()) != static_cast<ssize_t>(filler.size()))
      return -1;
  }
  std::vector<std::string> argv_s = {ERYTHRO_BINARY};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 2);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[1]);
  if (spawned != 0) {
    ::close(fds[0]);
    return -1;
  }
  for (int i = 0; i < 3000 && !ready(); ++i) ::usleep(20000);
  ::kill(pid, signal);
  // Now let it write: its remaining progress, the outputs of the steps done, its messages.
  char buf[4096];
  while (::read(fds[0], buf, sizeof buf) > 0) {
  }
  ::close(fds[0]);
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// States for run_interrupted: `path` exists; the CSV `path` has more than `rows` data rows.
std::function<bool()> exists(const std::string& path) {
  return [path] { return fs::exists(path); };
}
std::function<bool()> has_rows(const std::string& path, int rows) {
  return [path, rows] {
    std::ifstream in(path);
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    return std::count(text.begin(), text.end(), '\n') > rows + 1;
  };
}

// `args` without `flag` (the interrupted ramps print their progress: see run_interrupted).
Args without(Args args, const std::string& flag) {
  args.erase(std::remove(args.begin(), args.end(), flag), args.end());
  return args;
}

// Room in the pipe for the stretch ramp's first line and `lines` progress lines of up to 250
// bytes (they are about 95): it blocks after 10 to 20 lines, short of the ramp's 31.
size_t room_for(int lines) {
  return 200 + 250 * static_cast<size_t>(lines);
}

TEST_F(Cli, MdInterruptedKeepsItsStepsAndResumes) {
  // SIGINT once the first checkpoint is there: the run finishes its step, writes everything
  // and exits 130; --resume then completes it.
  const std::string out = file("i");
  EXPECT_EQ(run_interrupted(concat(kSmallMd, {"--out", out, "--steps", "100000000"}),
                            exists(out + "/md.checkpoint"), SIGINT),
            130);
  const json j = json::parse(read_text(out + "/md.json"));
  EXPECT_TRUE(j["interrupted"]);
  EXPECT_FALSE(j["completed"]);
  const int64_t done = j["steps"].get<int64_t>();
  EXPECT_GE(done, 100);
  const std::string csv = read_text(out + "/md.csv");
  EXPECT_THAT(csv, Not(HasSubstr("nan")));
  const Result r =
      run(concat(kSmallMd, {"--out", out, "--steps", std::to_string(done + 100), "--resume"}));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json::parse(read_text(out + "/md.json"))["steps"], done + 100);
}

TEST_F(Cli, MdWithATooLargeTimeStepStopsWithTheReason) {
  const Result r = run(concat(kSmallMd, {"--out", file("u"), "--steps", "5000", "--dt", "200"}));
  EXPECT_EQ(r.status, 4);
  EXPECT_THAT(r.err, ContainsRegex("md stopped: step [0-9]+: (the energy blew up|the predicted "
                                   "positions left the energy's domain)"));
  const std::string csv = read_text(file("u/md.csv"));  // the steps done, all finite
  EXPECT_THAT(csv, Not(HasSubstr("nan")));
  EXPECT_THAT(csv, Not(HasSubstr("inf")));
  EXPECT_FALSE(json::parse(read_text(file("u/md.json")))["failure"].get<std::string>().empty());
}

TEST_F(Cli, MdRejectsBadSettingsByName) {
  EXPECT_THAT(run_failing(concat(kSmallMd, {"--out", file("x"), "--omega-dt", "0.5"})).err,
              HasSubstr("--omega-dt"));
  EXPECT_THAT(run_failing(concat(kSmallMd, {"--out", file("x"), "--relax", "maybe"})).err,
              HasSubstr("--relax"));
  std::ofstream(file("bad.toml")) << "study = \"md\"\n[md]\nstep = 10\n";
  const Result r = run_failing({"md", "--scene", file("bad.toml"), "--out", file("x")});
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("bad.toml:3: unknown key 'md.step'"));
}

// The settings of md and md-check are their tables (studies/md_study.hpp, md_check.hpp): a bad
// value names its key or flag and the range; an unset setting shows what it takes.
TEST_F(Cli, MdSettingsComeFromTheirTables) {
  std::ofstream(file("bad.toml")) << "study = \"md\"\n[md]\nomega_dt = 0.5\n";
  Result r = run_failing({"md", "--scene", file("bad.toml"), "--out", file("never")});
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("bad.toml:3: md.omega_dt must be in (0, 0.3], not 0.5"));
  fs::remove(file("bad.toml"));
  r = run_failing({"md", "--omega-dt", "0.5", "--out", file("never"), "--dry-run"});
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--omega-dt: omega_dt must be in (0, 0.3], not 0.5"));
  r = run_failing({"md-check", "--thermal-start", "hot", "--out", file("never"), "--dry-run"});
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.err, HasSubstr("--thermal-start"));

  // The initial temperature is T0 unless given; --help says so.
  auto dry = [&](const Args& args) {
    const Result d = run(concat(args, {"--out", file("x"), "--dry-run"}));
    EXPECT_EQ(d.status, 0) << d.err;
    return json::parse(d.out);
  };
  EXPECT_EQ(dry({"md"})["initial_temperature_K"], 300);
  EXPECT_EQ(dry({"md", "--temperature", "250"})["initial_temperature_K"], 250);
  const json j = dry({"md", "--temperature", "250", "--initial-temperature", "100"});
  EXPECT_EQ(j["initial_temperature_K"], 100);
  EXPECT_EQ(j["temperature_K"], 250);
  EXPECT_THAT(run({"md", "--help"}).out, HasSubstr("start velocities (K) [T0]"));
  // md-check's averaging starts after a quarter of each thermal run unless given.
  EXPECT_EQ(dry({"md-check", "--thermal-steps", "4000"})["equilibration_steps"], 1000);
  EXPECT_EQ(dry({"md-check", "--equilibration", "10"})["equilibration_steps"], 10);
  r = run_failing({"md-check", "--thermal-steps", "100", "--equilibration", "100", "--out",
                   file("never"), "--dry-run"});
  EXPECT_THAT(r.err, HasSubstr("md_check.equilibration_steps (100) must be below "
                               "md_check.thermal_steps (100)"));
}

TEST_F(Cli, MdCheckDampedRunAndFireReachNewtonsMinimum) {
  std::ofstream(file("c.toml")) << "study = \"md-check\"\n"
                                << kSmallNetwork << "shape = \"biconcave\"\n"
                                << "[md_check]\nforces_pN = [5]\nthermal_steps = 4000\n"
                                   "equilibration_steps = 1000\ndamped_max_steps = 400000\n"
                                   "plot = false\n";
  const Result r = run({"md-check", "--scene", file("c.toml"), "--out", file("c"), "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(read_text(file("c/md_check.json")));
  ASSERT_EQ(j["forces"].size(), 1u);
  const json& f = j["forces"][0];
  EXPECT_TRUE(f["newton"]["converged"]);
  for (const char* m : {"damped", "fire"}) {
    // Both MD-style minimizers reach the Newton minimum: 1e-5 pN RMS, within 0.01 kBT, the
    // diameters within 0.1% (the time to solution is when they got there for good).
    EXPECT_LE(f[m]["residual_rms_pN"].get<double>(), 1e-5) << m;
    EXPECT_LT(std::abs(f[m]["energy_diff_kBT"].get<double>()), 1e-2) << m << f.dump();
    // The time to solution, recomputed from the run's own trace (damped.csv): the wall time of
    // the first sample after the last one whose diameters are not within 1e-3 of Newton's. The
    // start (the F = 0 shape) is outside, so it is after the start and before the end.
    const double tta = f[m]["time_to_accuracy_s"].get<double>();
    std::vector<std::vector<std::string>> trace;
    for (const auto& row : csv_rows(read_text(file("c/F5pN/damped.csv"))))
      if (row[0] == m) trace.push_back(row);
    ASSERT_GE(trace.size(), 2u) << m;
    const double ax = f["newton"]["axial_um"].get<double>();
    const double tr = f["newton"]["transverse_um"].get<double>();
    size_t first_inside = 0;
    for (size_t i = 0; i < trace.size(); ++i)
      if (std::abs(std::stod(trace[i][5]) - ax) > 1e-3 * ax ||
          std::abs(std::stod(trace[i][6]) - tr) > 1e-3 * tr)
        first_inside = i + 1;
    ASSERT_GT(first_inside, 0u) << m << ": the start is within the accuracy";
    ASSERT_LT(first_inside, trace.size()) << m << ": the end is not";
    EXPECT_NEAR(tta, std::stod(trace[first_inside][2]), 1e-5 * tta + 1e-9) << m;
    EXPECT_LE(tta, f[m]["wall_s"].get<double>()) << m;
    for (const char* d : {"axial_um", "transverse_um"})
      EXPECT_NEAR(f[m][d].get<double>(), f["newton"][d].get<double>(),
                  1e-3 * f["newton"][d].get<double>())
          << m << " " << d;
  }
  // The damped run (Berendsen at T0 = 0: the slowest modes overdamped) is the slower by far.
  EXPECT_GT(f["damped"]["steps"].get<int64_t>(), 10 * f["fire"]["steps"].get<int64_t>());
  EXPECT_NEAR(f["md"]["temperature_K"]["mean"].get<double>(), 300, 30);
  EXPECT_TRUE(fs::exists(file("c/md_check.csv")));
  EXPECT_TRUE(fs::exists(file("c/F5pN/md.csv")));
  EXPECT_TRUE(fs::exists(file("c/F5pN/damped.csv")));
}

// ---- erythro stretch: interrupted and resumed ------------------------------------------------

// The 500-vertex network on the biconcave surface, stretched to 30 pN in 30 load steps (about
// 0.05 s each).
constexpr int kRampSteps = 30;
const Args kSmallRamp = {"stretch",
                         "--level",
                         "3",
                         "--vertices",
                         "500",
                         "--seed",
                         "2",
                         "--shape",
                         "biconcave",
                         "--force-max",
                         "30",
                         "--steps",
                         std::to_string(kRampSteps),
                         "--no-plot",
                         "--quiet"};

TEST_F(Cli, StretchInterruptedKeepsItsStepsAndResumesToTheSameRamp) {
  // The ramp without interruption.
  const Result a = run(concat(kSmallRamp, {"--out", file("a"), "--snapshots", "15,30"}));
  ASSERT_EQ(a.status, 0) << a.err;
  const std::string full = read_text(file("a/tweezers.csv"));

  // SIGINT after a few steps: exit 130, the steps done in tweezers.csv and tweezers.json, and
  // the checkpoint.
  const std::string out = file("b");
  const Args b = concat(kSmallRamp, {"--out", out, "--snapshots", "15,30"});
  ASSERT_EQ(run_interrupted(without(b, "--quiet"), has_rows(out + "/tweezers.csv", 3), SIGINT,
                            room_for(4)),
            130);
  const json j = json::parse(read_text(out + "/tweezers.json"));
  EXPECT_TRUE(j["interrupted"]);
  EXPECT_FALSE(j["completed"]);
  const size_t done = j["steps"].size();
  EXPECT_GE(done, 3u);
  ASSERT_LT(done, kRampSteps + 1u) << "the ramp ended before the signal: make it longer";
  const auto rows = csv_rows(read_text(out + "/tweezers.csv"));
  ASSERT_EQ(rows.size(), done);  // the CSV and the JSON agree on the steps done
  for (size_t k = 0; k < done; ++k) {
    EXPECT_EQ(rows[k][0], std::to_string(k));
    EXPECT_EQ(rows[k][12], "accuracy");
    EXPECT_EQ(rows[k][13], "verified");
  }
  EXPECT_TRUE(fs::exists(out + "/tweezers.checkpoint"));
  EXPECT_THAT(read_text(out + "/tweezers.csv"), Not(HasSubstr("nan")));

  // Resuming with other settings is refused by name, the outputs untouched.
  const std::string before = read_text(out + "/tweezers.csv");
  const Result c = run(concat(b, {"--resume", "--k-bend", "100"}));
  EXPECT_EQ(c.status, 2);
  EXPECT_THAT(
      c.err, AllOf(HasSubstr("tweezers.checkpoint"), HasSubstr("'parameters.k_bend_kBT' differs")));
  const Result d = run(concat(b, {"--resume", "--accuracy", "1e-5"}));
  EXPECT_THAT(d.err, HasSubstr("'stopping.accuracy' differs"));
  EXPECT_EQ(read_text(out + "/tweezers.csv"), before);

  // --resume continues it to the end: the same ramp as without the interruption.
  const Result r = run(concat(b, {"--resume"}));
  ASSERT_EQ(r.status, 0) << r.err;
  const json k = json::parse(read_text(out + "/tweezers.json"));
  EXPECT_TRUE(k["completed"]);
  EXPECT_EQ(k["resumed_steps"], done);
  // Bit for bit the uninterrupted ramp (the checkpoint restores the Newton solver's
  // preconditioner, which it carries from step to step): every column but the wall time.
  const auto want = csv_rows(full), got = csv_rows(read_text(out + "/tweezers.csv"));
  ASSERT_EQ(got.size(), want.size());
  for (size_t s = 0; s < want.size(); ++s) {
    ASSERT_EQ(got[s].size(), 15u);
    for (int col = 0; col < 15; ++col) {
      if (col == 11) continue;  // wall_s
      EXPECT_EQ(got[s][col], want[s][col]) << "step " << s << ", column " << col;
    }
  }
  for (const char* f : {"stretch_15pN.vtp", "stretch_30pN.vtp"})
    EXPECT_EQ(read_text(out + "/" + f), read_text(file("a/") + f)) << f;
  EXPECT_EQ(read_text(out + "/sections.csv"), read_text(file("a/sections.csv")));
}

TEST_F(Cli, StretchStopsOnSigtermAndResumesTwice) {
  const std::string out = file("t");
  const Args t = concat(kSmallRamp, {"--out", out});
  ASSERT_EQ(run_interrupted(without(t, "--quiet"), has_rows(out + "/tweezers.csv", 2), SIGTERM,
                            room_for(3)),
            130);
  const json j = json::parse(read_text(out + "/tweezers.json"));
  EXPECT_TRUE(j["interrupted"]);
  EXPECT_EQ(csv_rows(read_text(out + "/tweezers.csv")).size(), j["steps"].size());
  // A resumed run that is interrupted again resumes again.
  const int done = static_cast<int>(j["steps"].size());
  ASSERT_EQ(run_interrupted(without(concat(t, {"--resume"}), "--quiet"),
                            has_rows(out + "/tweezers.csv", done + 2), SIGINT, room_for(4)),
            130);
  const Result r = run(concat(t, {"--resume"}));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(csv_rows(read_text(out + "/tweezers.csv")).size(), kRampSteps + 1u);
  // Resuming a finished ramp recomputes nothing and rewrites the same results.
  const std::string csv = read_text(out + "/tweezers.csv");
  const Result again = run(concat(t, {"--resume"}));
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_EQ(read_text(out + "/tweezers.csv"), csv);
  EXPECT_EQ(json::parse(read_text(out + "/tweezers.json"))["resumed_steps"], kRampSteps + 1);
}

// A relaxation can converge to a shape that passes through itself (Eq. 1 has no self-contact
// term): the sphere deflated in one step to reduced volume ~0.4. It is no cell, and the program
// says so: exit 4, the crossing triangles named, summary.json's self_intersecting.
TEST_F(Cli, RelaxToAShapeThroughItselfSaysItIsNoCell) {
  make_level3("sphere.ply");
  const Result r = run({"relax", file("sphere.ply"), "--out", file("out"), "--preset", "deflation",
                        "--reference", "per_link", "--L0", "540", "--volume", "5.5e10", "--quiet"});
  EXPECT_EQ(r.status, 4) << r.err;
  EXPECT_NE(r.err.find("not a cell"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("intersect"), std::string::npos) << r.err;
  const json s = json::parse(read_text(file("out/summary.json")));
  EXPECT_EQ(s["stop_reason"], "accuracy");  // converged, and still no cell
  EXPECT_EQ(s["minimum"], "verified");
  EXPECT_TRUE(s["self_intersecting"].get<bool>());
}
