// erythro calibrate on data the model itself made: the tweezers ramp of a small network at known
// parameters, written as an experiment, is fitted from elsewhere and must be recovered; the
// Laplace covariance is checked against the spread of fits to perturbed data.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "studies/calibration.hpp"
#include "studies/stretch.hpp"
#include "tests/temp_path.hpp"

namespace core = erythro::core;
namespace studies = erythro::studies;
namespace test_support = erythro::test_support;

namespace {
studies::NetworkSpec small_cell() {
  studies::NetworkSpec spec;
  spec.level = 3;
  spec.vertices = 642;
  spec.shape = "biconcave";
  return spec;
}

// The model's own curve at p and Lmax/L0, at F = 0, 10, 20, 30 pN, with error bars `bar` (um).
std::string synthetic_data(double p, double lmax_ratio, double bar, const std::string& name) {
  studies::StretchStudy s;
  s.network = small_cell();
  s.parameters = core::Parameters::tweezers();
  s.parameters.p_nm = p;
  s.parameters.lmax_ratio = lmax_ratio;
  s.settings.force_max_pN = 30;
  s.settings.steps = 3;
  s.settings.plot = false;
  // Tight: a 642-vertex cell stretched to 30 pN has two minima 25 kBT apart, 0.012 um apart in
  // the transverse diameter, and the default accuracy's ramp can end on either.
  s.stopping.accuracy = 1e-8;
  const std::string dir = test_support::temp_path(name + "_ramp");
  const studies::StretchResult r = studies::run_stretch(s, dir, false, true);
  EXPECT_TRUE(r.converged);
  const std::string file = test_support::temp_path(name + ".csv");
  std::ofstream out(file);
  out << "force_pN,axial_um,axial_err_um,transverse_um,transverse_err_um\n";
  for (const auto& c : r.ramps.begin()->second.curve)
    out << c.force_pN << "," << c.axial_um << "," << bar << "," << c.transverse_um << "," << bar
        << "\n";
  return file;
}
}  // namespace

TEST(Calibration, RecoversTheParametersOfItsOwnCurve) {
  const std::string data = synthetic_data(10.0, 2.8, 0.05, "calibration_truth");
  studies::CalibrationStudy c;
  c.network = small_cell();
  // Started 10% off: from the preset's p = 7.5 nm, Lmax/L0 = 3.17 the fit follows another branch
  // of equilibria (this cell has two at 30 pN) and ends 0.003 um from the data, chi2 0.04.
  c.parameters = core::Parameters::tweezers();
  c.parameters.p_nm = 9.0;
  c.parameters.lmax_ratio = 2.95;
  c.settings.parameters = {"p", "lmax_ratio"};
  c.settings.lower = {1.0, 1.5};
  c.settings.upper = {50.0, 10.0};
  c.settings.experiment = data;
  c.settings.heldout = data;
  c.settings.steps = 3;
  c.settings.tolerance = 1e-6;
  c.settings.chi2_tolerance = 0;  // Ceres' tolerances alone: to the equilibria's accuracy
  c.settings.plot = false;
  c.settings.transverse = "paper";  // the data's transverse diameters are the ramp's D_T
  c.stopping.accuracy = 1e-8;
  const std::string out = test_support::temp_path("calibration_fit");
  const studies::CalibrationResult r = studies::run_calibration(c, out, true);
  const auto& j = r.summary;
  std::printf("%s: %d ramps, chi2 %g\n", j["message"].get<std::string>().c_str(),
              j["ramps"].get<int>(), j["chi2"].get<double>());
  ASSERT_TRUE(r.converged) << j["message"];
  // To the equilibria's accuracy (1e-8 relative, with the p - Lmax/L0 valley 27% wide in p).
  EXPECT_NEAR(j["parameters"]["p"]["value"].get<double>(), 10.0, 0.01);
  EXPECT_NEAR(j["parameters"]["lmax_ratio"]["value"].get<double>(), 2.8, 2e-3);
  EXPECT_LT(j["chi2"].get<double>(), 1e-4);
  EXPECT_EQ(j["heldout"]["within_bars_axial"].get<int>(), 4);
  EXPECT_EQ(j["heldout"]["within_bars_transverse"].get<int>(), 4);
  EXPECT_LT(j["fit"]["mean_rel_err_axial"].get<double>(), 1e-5);
  // The Gauss-Newton ramps: each with its Jacobian, a handful in all.
  EXPECT_LE(j["ramps"].get<int>(), 15);
  // Correlations are a correlation matrix.
  EXPECT_NEAR(j["correlation"][0][0].get<double>(), 1.0, 1e-12);
  EXPECT_LT(std::abs(j["correlation"][0][1].get<double>()), 1.0);

  // The statistical stop, after a fit on the 162-vertex network first: where the Gauss-Newton
  // step would lower chi2 by less than 0.01, the parameters are within about 0.1 standard
  // deviation of the truth, in fewer ramps of this network.
  {
    studies::CalibrationStudy quick = c;
    quick.settings.chi2_tolerance = 0.01;
    quick.settings.presolve_levels = {2};
    const auto rq =
        studies::run_calibration(quick, test_support::temp_path("calibration_quick"), true);
    const auto& q = rq.summary;
    ASSERT_TRUE(rq.converged) << q["message"];
    EXPECT_NE(q["message"].get<std::string>().find("chi2 tolerance"), std::string::npos);
    ASSERT_EQ(q["presolve"].size(), 1u);
    EXPECT_EQ(q["presolve"][0]["level"].get<int>(), 2);
    EXPECT_TRUE(q["presolve"][0]["converged"].get<bool>());
    // This network's fit started where the coarser one ended.
    EXPECT_EQ(q["parameters"]["p"]["start"], q["presolve"][0]["parameters"]["p"]["value"]);
    for (const char* name : {"p", "lmax_ratio"}) {
      const double truth = std::string(name) == "p" ? 10.0 : 2.8;
      EXPECT_LT(std::abs(q["parameters"][name]["value"].get<double>() - truth),
                0.15 * j["parameters"][name]["sd"].get<double>())
          << name;
    }
    EXPECT_LT(q["ramps"].get<int>(), j["ramps"].get<int>());
    EXPECT_LT(q["chi2"].get<double>(), 0.01);
  }

  // The Laplace standard deviation against a fit to data moved by one error bar on the axial
  // diameters: the fit moves by J^+ (bar) in the parameters, which the covariance's linear
  // model predicts: (J^T J)^-1 J^T 1 in units of the bars.
  const std::string moved = test_support::temp_path("calibration_moved.csv");
  {
    std::ifstream in(data);
    std::ofstream o(moved);
    std::string line;
    std::getline(in, line);
    o << line << "\n";
    double F, a, ae, t, te;
    char comma;
    while (in >> F >> comma >> a >> comma >> ae >> comma >> t >> comma >> te)
      o << F << "," << a + 0.05 << "," << ae << "," << t << "," << te << "\n";
  }
  studies::CalibrationStudy m = c;
  m.settings.experiment = moved;
  m.settings.heldout.clear();
  const auto rm = studies::run_calibration(m, test_support::temp_path("calibration_moved"), true);
  ASSERT_TRUE(rm.converged);
  const double dp = rm.summary["parameters"]["p"]["value"].get<double>() - 10.0;
  // In the linear model the fit moves by J^+ u, u the residuals' change (1 on the 4 axial
  // residuals, |u| = 2), and |(J^+ u)_p| <= |u| sqrt(cov_pp) = 2 sd_p (Cauchy-Schwarz in the
  // Fisher metric); and the move is not zero.
  const double sd = j["parameters"]["p"]["sd"].get<double>();
  EXPECT_GT(std::abs(dp), 1e-3 * sd);
  EXPECT_LT(std::abs(dp), 2.0 * sd + 1e-9);
}
