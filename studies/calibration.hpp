#pragma once
// Calibration of the model's parameters to optical-tweezers data (docs/studies.md,
// "Calibration"): weighted least squares over the diameters at the experiment's forces,
//   chi2(theta) = sum_i ((D_i(theta) - D_i^exp) / sigma_i)^2 + sum_j ((theta_j - theta_j0) /
//   s_j)^2,
// the second sum a Gaussian prior where the scene gives one. Each evaluation is one force ramp
// (studies/tweezers.hpp) warm-started from the last; the Jacobian dD_i/dtheta_j comes from the
// same ramp by the implicit-function theorem (minimizers/sensitivity.hpp), one factorization per
// load step for all parameters. Levenberg-Marquardt is Ceres Solver's trust-region LM (bounds,
// step control and the stopping rules are a well-kept library's, not ours); the derivative-free
// alternative for comparison is NLopt's BOBYQA on the same ramps.
//
// At the fit, the Laplace (Fisher) approximation gives the covariance (J^T W J + prior)^-1,
// W = diag(1/sigma^2); its eigen-decomposition in relative coordinates (d theta / theta) says
// which combinations the curve determines. The held-out data set is never seen by the fit; it is
// compared with the fitted model's prediction, with the prediction's 95% band.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/parameters.hpp"
#include "studies/network.hpp"
#include "studies/relax.hpp"
#include "studies/settings.hpp"

namespace erythro::studies {

// The [calibrate] table of a scene (docs/cli.md, `erythro calibrate`).
struct CalibrationSettings {
  // What is fitted: model parameters (core/parameter_derivatives.hpp), started at the scene's
  // [parameters] values.
  std::vector<std::string> parameters = {"p", "lmax_ratio"};
  std::vector<double> lower, upper;  // bounds, one per parameter (empty: positive, unbounded)
  std::vector<double> prior_sd;      // Gaussian prior about the start, one per parameter (0: none)
  std::string experiment;            // the data fitted (tweezers CSV)
  std::string heldout;               // data predicted, never fitted (empty: none)
  int steps = 12;                    // load steps of each ramp, up to the data's largest force
  int max_iterations = 20;
  double tolerance = 1e-4;  // relative change of chi2 and of the parameters that stops the fit
  // The statistical stop: where the Gauss-Newton step would lower chi2 by less than this, the
  // parameters are within sqrt(chi2_tolerance) standard deviations of the linearized optimum
  // (0: off).
  double chi2_tolerance = 0.01;
  std::string method = "levenberg_marquardt";  // or "bobyqa" (derivative-free, for comparison)
  // Coarser networks fitted first, coarsest first, each started at the last one's optimum: the
  // icosahedron networks of these levels (10 4^level + 2 vertices) on the scene's shape,
  // coarse-grained to their links. Their ramps cost a fraction of the scene network's, and the
  // optimum moves little between them (docs/studies.md). Empty: the scene's network alone.
  std::vector<double> presolve_levels;
  // The model's transverse diameter compared with the data's: "width", the cell's projected
  // width perpendicular to the stretch in the image plane (what the microscope measures), or
  // "paper", the paper's D_T (the largest distance from the axis; studies/tweezers.hpp).
  std::string transverse = "width";
  bool plot = true;
};
const std::vector<Setting<CalibrationSettings>>& calibration_settings();

struct CalibrationStudy {
  NetworkSpec network;
  core::Parameters parameters;  // the start (before coarse-graining)
  bool reference_chosen = false;
  CalibrationSettings settings;
  Stopping stopping;
  std::string scene;
  nlohmann::json to_json() const;  // the resolved settings (--dry-run); reads the data files
};

// The fitted model's diameters at a load step, with their standard deviations from the
// covariance (calibration.csv's row; the 95% band is 1.96 sd).
struct CalibratedPoint {
  double force_pN, axial_um, axial_sd_um, transverse_um, transverse_sd_um;
};

struct CalibrationResult {
  nlohmann::json summary;  // calibration.json
  bool converged = false;  // the fit stopped on its tolerance, every ramp at verified minima
  std::vector<CalibratedPoint> curve;  // calibration.csv
};

// Fits into `out`: calibration.json, calibration.csv (the fitted curve and its standard
// deviation per load step), ramp/ (the last ramp's outputs). One progress line per ramp unless
// `quiet`. Throws erythro::Error for bad settings or data (before any ramp). `given`: the start
// in memory instead of study.network's (the Python module's Mesh), as for run_stretch.
CalibrationResult run_calibration(const CalibrationStudy& study, const std::string& out,
                                  bool quiet = false, const GivenStart* given = nullptr);

}  // namespace erythro::studies
