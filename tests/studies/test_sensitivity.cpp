// Sensitivities by the implicit-function theorem (minimizers/sensitivity.hpp) against central
// differences of whole ramps: the tweezers ramp on a small biconcave network, run at theta and
// theta +- h, each step a tightly converged verified minimum. They agree to 1e-6 relative
// (about the central difference's own error); the test allows 2e-5.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/parameter_derivatives.hpp"
#include "studies/network.hpp"
#include "studies/relax_study.hpp"
#include "studies/tweezers.hpp"
#include "tests/temp_path.hpp"

namespace core = erythro::core;
namespace studies = erythro::studies;
namespace test_support = erythro::test_support;

namespace {
struct Net {
  studies::StartNetwork start;
  core::Parameters params;
};
// The 642-vertex biconcave network as `erythro stretch --level 3 --vertices 642 --shape
// biconcave` builds it (per-link reference, coarse-grained parameters).
const Net& network() {
  static const Net n = [] {
    Net n;
    studies::NetworkSpec spec;
    spec.level = 3;
    spec.vertices = 642;
    spec.shape = "biconcave";
    n.params = core::Parameters::tweezers();
    n.params.reference = core::Reference::per_link;
    n.start = studies::make_network(spec, n.params.L0_nm);
    if (n.start.coarse_grain) n.params = n.params.coarse_grained(n.start.mean_link_nm);
    return n;
  }();
  return n;
}

constexpr double kForce = 30;  // pN: a 25% axial stretch of this 7.6-um cell

// The diameters at the ramp's last step (F = force) and, with `which`, its sensitivities.
studies::RampResult ramp(const core::Parameters& p, double force,
                         const std::vector<std::string>& which, const std::string& dir) {
  studies::RampSettings rs;
  rs.force_max_pN = force;
  rs.steps = 2;
  rs.relax.tolerances.residual_rms_pN = 1e-10;
  rs.progress = false;
  rs.sensitivities = studies::sensitivity_parameters(which, p, false, 0);
  std::filesystem::create_directories(dir);
  return studies::tweezers_ramp(network().start.surface, network().start.reference, p, rs, dir);
}

// sensitivities.csv's rows at force F: parameter -> (d_axial, d_transverse, d_width, residual).
std::map<std::string, std::array<double, 4>> read_rows(const std::string& file, double F) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "force_pN,parameter,value,d_axial_um,d_transverse_um,d_width_um,solve_residual");
  std::map<std::string, std::array<double, 4>> rows;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string f, name, value, a, t, w, r;
    std::getline(ss, f, ','), std::getline(ss, name, ','), std::getline(ss, value, ',');
    std::getline(ss, a, ','), std::getline(ss, t, ','), std::getline(ss, w, ',');
    std::getline(ss, r, ',');
    if (std::stod(f) == F) rows[name] = {std::stod(a), std::stod(t), std::stod(w), std::stod(r)};
  }
  return rows;
}
}  // namespace

TEST(Sensitivity, MatchesCentralDifferencesOfWholeRamps) {
  const Net& n = network();
  const std::vector<std::string> which = {
      "p",         "L0",       "q",          "k_bend",        "theta0",
      "k_surface", "k_volume", "lmax_ratio", "scale_inplane", "force"};
  const std::string dir = test_support::temp_path("sensitivity_ramp");
  const studies::RampResult base = ramp(n.params, kForce, which, dir);
  ASSERT_TRUE(base.converged);
  const auto rows = read_rows(dir + "/sensitivities.csv", kForce);
  ASSERT_EQ(rows.size(), which.size());
  for (const std::string& w : which) {
    // Relative steps of 1e-3: the central difference's truncation error is ~1e-6 of the
    // derivative, the equilibria's error estimates ~1e-9 um, so the difference holds 4 digits.
    const auto m = core::model_parameter_from_string(w);
    core::Parameters plus = n.params, minus = n.params;
    double h, force_plus = kForce, force_minus = kForce;
    if (m) {
      const double v = core::value_of(plus, *m);
      h = 1e-3 * std::abs(v);
      core::set_value(plus, *m, v + h);
      core::set_value(minus, *m, v - h);
    } else {
      h = 1e-3 * kForce;
      force_plus += h, force_minus -= h;
    }
    const auto rp = ramp(plus, force_plus, {}, test_support::temp_path("sensitivity_plus"));
    const auto rm = ramp(minus, force_minus, {}, test_support::temp_path("sensitivity_minus"));
    ASSERT_TRUE(rp.converged && rm.converged) << w;
    const auto& sp = rp.steps.back();
    const auto& sm = rm.steps.back();
    const double fd[3] = {
        (sp["axial_um"].get<double>() - sm["axial_um"].get<double>()) / (2 * h),
        (sp["transverse_um"].get<double>() - sm["transverse_um"].get<double>()) / (2 * h),
        (sp["width_um"].get<double>() - sm["width_um"].get<double>()) / (2 * h)};
    const auto& ift = rows.at(w);
    EXPECT_LT(ift[3], 1e-8) << w << ": the solve's residual";
    for (int k = 0; k < 3; ++k) {
      std::printf("%-10s %d  IFT %+.8e  FD %+.8e  rel %.1e\n", w.c_str(), k, ift[k], fd[k],
                  std::abs(ift[k] - fd[k]) / std::abs(fd[k]));
      EXPECT_NEAR(ift[k], fd[k], 2e-5 * std::abs(fd[k]) + 1e-12) << w << " observable " << k;
    }
  }
}

// relax's summary.json: the shape's observables' derivatives against relaxations at theta +- h.
TEST(Sensitivity, RelaxSummaryMatchesCentralDifferences) {
  const Net& n = network();
  auto relaxed = [&](double p_nm, const std::vector<std::string>& which) {
    studies::RelaxStudy study;
    study.mesh = "biconcave (test)";
    study.parameters = n.params;  // the network's own parameters: no coarse-graining here
    study.parameters.p_nm = p_nm;
    study.settings.tweezers_force_pN = kForce;
    study.settings.sensitivities = which;
    study.stopping.accuracy = 1e-9;
    studies::NetworkInput in{n.start.surface, n.start.reference,
                             core::tweezers_loads(n.start.surface.x, kForce)};
    const studies::RelaxOutcome o = studies::relax_network(std::move(in), study, false, true);
    // relaxed.vtp's dx_d<name>: one tangent per parameter, every junction.
    EXPECT_EQ(o.tangents.size(), which.size());
    for (const auto& [name, dx] : o.tangents) EXPECT_EQ(dx.cols(), o.relaxed.x.cols()) << name;
    return o.summary;
  };
  const double p = n.params.p_nm, h = 1e-3 * p;
  const auto base = relaxed(p, {"p", "force"});
  const auto plus = relaxed(p + h, {}), minus = relaxed(p - h, {});
  const auto& s = base["sensitivities"]["p"];
  EXPECT_EQ(s["value"].get<double>(), p);
  // (The volume, held by Eq. 2, moves by less than the differences resolve.)
  for (const char* q : {"diameter_um", "thickness_um", "area_nm2"}) {
    const double fd = (plus[q].get<double>() - minus[q].get<double>()) / (2 * h);
    const double ift = s[std::string("d_") + q].get<double>();
    std::printf("relax d%s/dp  IFT %+.8e  FD %+.8e\n", q, ift, fd);
    // The difference resolves the value to the relaxations' accuracy (1e-9 relative) only.
    EXPECT_NEAR(ift, fd, 1e-4 * std::abs(fd) + 1e-9 * std::abs(base[q].get<double>()) / h) << q;
  }
  // Each term's energy: its explicit part plus g_term . dx/dp.
  for (const char* t : {"wlc", "plaquette", "bending", "surface", "volume", "load", "total"}) {
    const double fd =
        (plus["energy_pN_nm"][t].get<double>() - minus["energy_pN_nm"][t].get<double>()) / (2 * h);
    const double ift = s["d_energy_pN_nm"][t].get<double>();
    std::printf("relax dE_%s/dp  IFT %+.8e  FD %+.8e\n", t, ift, fd);
    EXPECT_NEAR(
        ift, fd,
        1e-4 * std::abs(fd) + 1e-6 * std::abs(base["energy_pN_nm"]["total"].get<double>()) / h)
        << t;
  }
  EXPECT_TRUE(base["sensitivities"]["force"].contains("d_diameter_um"));
}

// With coarse-graining the network's L0 is its mean link, whatever the flag: the flag's L0
// reaches the network through p / c, k_surface c^2, k_volume c^3, theta0 and a table's scale
// (c = mean / L0).
TEST(Sensitivity, CoarseGrainingChainsL0ToTheNetworksParameters) {
  core::Parameters flags;
  flags.theta0_deg = 1;
  const double mean = 150, L0 = flags.L0_nm, c = mean / L0;
  const auto s = studies::sensitivity_parameters({"L0", "k_bend", "force"}, flags, true, mean);
  ASSERT_EQ(s.size(), 3u);
  std::map<core::ModelParameter, double> chain(s[0].chain.begin(), s[0].chain.end());
  EXPECT_EQ(chain.count(core::ModelParameter::L0), 0u);
  EXPECT_NEAR(chain.at(core::ModelParameter::p), flags.p_nm / mean, 1e-8 * flags.p_nm / mean);
  EXPECT_NEAR(chain.at(core::ModelParameter::k_surface), -2 * flags.k_surface * c * c / L0,
              1e-6 * flags.k_surface * c * c / L0);
  EXPECT_NEAR(chain.at(core::ModelParameter::k_volume), -3 * flags.k_volume * c * c * c / L0,
              1e-6 * flags.k_volume * c * c * c / L0);
  // theta0' is about c theta0: d theta0'/dL0 about -c theta0 / L0.
  EXPECT_NEAR(chain.at(core::ModelParameter::theta0), -c * flags.theta0_deg / L0,
              1e-2 * c * flags.theta0_deg / L0);
  // A table's axes scale with c (the other laws do not read it).
  EXPECT_NEAR(chain.at(core::ModelParameter::link_table_scale), -mean / (L0 * L0),
              1e-8 * mean / (L0 * L0));
  EXPECT_EQ(chain.size(), 5u);
  ASSERT_EQ(s[1].chain.size(), 1u);  // k_bend is kept by the coarse-graining
  EXPECT_NEAR(s[1].chain[0].second, 1.0, 1e-9);
  EXPECT_TRUE(s[2].chain.empty());  // the force
}
