#include "studies/calibration.hpp"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <nlopt.hpp>

#include "base/atomic_file.hpp"
#include "base/error.hpp"
#include "base/format.hpp"
#include "core/parameter_derivatives.hpp"
#include "studies/experiment.hpp"
#include "studies/parameter_settings.hpp"
#include "studies/stretch.hpp"
#include "studies/tweezers.hpp"

namespace erythro::studies {

namespace {
// The model parameters a fit can move: every one but the integer hardening exponent.
std::vector<std::string> fittable_names() {
  std::vector<std::string> names;
  for (const std::string& n : core::model_parameter_names())
    if (!core::is_integer(*core::model_parameter_from_string(n))) names.push_back(n);
  return names;
}
}  // namespace

const std::vector<Setting<CalibrationSettings>>& calibration_settings() {
  using S = CalibrationSettings;
  ERYTHRO_SETTINGS_TABLE(
      static const std::vector<Setting<S>> table = {
          {.key = "parameters",
           .flag = "--fit",
           .member = &S::parameters,
           .unit = "",
           .help = "the model parameters fitted, started at the [parameters] values",
           .choices = fittable_names()},
          {.key = "lower",
           .member = &S::lower,
           .unit = "flag units",
           .help = "lower bounds, one per fitted parameter (none: positive)"},
          {.key = "upper",
           .member = &S::upper,
           .unit = "flag units",
           .help = "upper bounds, one per fitted parameter (none: unbounded)"},
          {.key = "prior_sd",
           .member = &S::prior_sd,
           .unit = "flag units",
           .help = "standard deviations of Gaussian priors about the start values, one per "
                   "fitted parameter (0: none; none: no priors)",
           .lo = 0},
          {.key = "experiment",
           .flag = "--experiment",
           .member = &S::experiment,
           .unit = "",
           .help = "the tweezers data fitted (CSV as for stretch --experiment)",
           .is_file = true},
          {.key = "heldout",
           .flag = "--heldout",
           .member = &S::heldout,
           .unit = "",
           .help = "tweezers data the fitted model predicts and the fit never sees",
           .is_file = true},
          {.key = "steps",
           .flag = "--steps",
           .member = &S::steps,
           .unit = "",
           .help = "load steps of each ramp, evenly spaced up to the data's largest force",
           .lo = 1,
           .hi = 100000},
          {.key = "max_iterations",
           .flag = "--max-iterations",
           .member = &S::max_iterations,
           .unit = "",
           .help = "iterations of the fit (Levenberg-Marquardt steps; BOBYQA: 10x ramps)",
           .lo = 1,
           .hi = 10000},
          {.key = "tolerance",
           .flag = "--tolerance",
           .member = &S::tolerance,
           .unit = "",
           .help = "relative change of chi2 or of the parameters below which the fit stops",
           .lo = 0,
           .lo_open = true},
          {.key = "presolve_levels",
           .flag = "--presolve-levels",
           .member = &S::presolve_levels,
           .unit = "",
           .help = "icosahedron levels of coarser networks (the scene's shape, coarse-grained) "
                   "fitted first, coarsest first, each from the last one's optimum (none: the "
                   "scene's network alone)"},
          {.key = "chi2_tolerance",
           .flag = "--chi2-tolerance",
           .member = &S::chi2_tolerance,
           .unit = "",
           .help = "the fit stops where the Gauss-Newton step would lower chi2 by less than this "
                   "(the parameters are then within its square root of a standard deviation of "
                   "the optimum; 0: off)",
           .lo = 0},
          {.key = "method",
           .flag = "--method",
           .member = &S::method,
           .unit = "",
           .help = "Levenberg-Marquardt on the IFT Jacobian (Ceres), or derivative-free BOBYQA "
                   "(NLopt) for comparison",
           .choices = {"levenberg_marquardt", "bobyqa"}},
          {.key = "transverse",
           .flag = "--transverse",
           .member = &S::transverse,
           .unit = "",
           .help = "the model's transverse diameter compared with the data: the projected width "
                   "in the image plane, as the microscope sees it, or the paper's D_T",
           .choices = {"width", "paper"}},
          {.key = "plot",
           .flag = "--no-plot",
           .member = &S::plot,
           .unit = "",
           .help = "draw calibration.png (the flag: no figure)",
           .fingerprint = false},
      };)
  return table;
}

nlohmann::json CalibrationStudy::to_json() const {
  nlohmann::json j = {{"study", "calibrate"},
                      {"network", network.describe()},
                      {"parameters", studies::to_json(parameters)},
                      {"stopping", stopping.to_json()},
                      {"experiment_points", read_tweezers_csv(settings.experiment).size()}};
  if (!settings.heldout.empty()) j["heldout_points"] = read_tweezers_csv(settings.heldout).size();
  j.update(settings_json(calibration_settings(), settings));
  return network.with_units(j);
}

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// One ramp's diameters at its load steps and, with the Jacobian, their derivatives per unit
// of each fitted parameter (flag units).
struct Evaluation {
  Eigen::VectorXd theta;
  std::vector<double> force;
  Eigen::VectorXd axial, transverse;      // um, per step
  Eigen::MatrixXd d_axial, d_transverse;  // um per unit, step x parameter
  bool jacobian = false;
};

// A data point's residuals: the model interpolated linearly in the force between its steps
// (so the interpolant's derivative is the interpolated derivative, exactly).
struct Interpolant {
  int k = 0;
  double w = 0;
};
Interpolant interpolant(const std::vector<double>& force, double F) {
  for (size_t k = 0; k + 1 < force.size(); ++k)
    if (F <= force[k + 1] || k + 2 == force.size())
      return {static_cast<int>(k), (F - force[k]) / (force[k + 1] - force[k])};
  return {};
}

// The force ramp as a function of the fitted parameters.
class RampModel {
 public:
  RampModel(const CalibrationStudy& study, const std::string& dir, double force_max, bool quiet,
            const GivenStart* given)
      : study_(study), dir_(dir), quiet_(quiet) {
    const StudyStart begun =
        study_start(study.network, study.parameters, study.reference_chosen, given);
    start_ = begun.network;
    reference_ = begun.parameters.reference;
    for (const std::string& name : study.settings.parameters)
      which_.push_back(*core::model_parameter_from_string(name));
    rs_.force_max_pN = force_max;
    rs_.steps = study.settings.steps;
    rs_.keep_shapes = true;  // the next ramp's warm starts
    rs_.relax.solver = SolverKind::newton;
    study.stopping.apply_to(rs_.relax);
    rs_.progress = false;
  }
  int parameters() const { return static_cast<int>(which_.size()); }
  Eigen::VectorXd start_values() const {
    core::Parameters p = study_.parameters;
    Eigen::VectorXd t(parameters());
    for (int j = 0; j < parameters(); ++j) t[j] = core::value_of(p, which_[j]);
    return t;
  }
  // The ramp at theta; false if a step is not a verified minimum (the fit then steps back).
  bool evaluate(const Eigen::VectorXd& theta, bool jacobian, Evaluation& e) {
    const auto t0 = Clock::now();
    core::Parameters user = study_.parameters;
    for (int j = 0; j < parameters(); ++j) core::set_value(user, which_[j], theta[j]);
    user.reference = reference_;
    try {
      user.validate();
    } catch (const Error&) {
      return false;
    }
    const core::Parameters net =
        start_.coarse_grain ? user.coarse_grained(start_.mean_link_nm) : user;
    RampSettings rs = rs_;
    if (jacobian)
      rs.sensitivities = sensitivity_parameters(study_.settings.parameters, user,
                                                start_.coarse_grain, start_.mean_link_nm);
    // Warm starts: the nearest of the last converged ramps (in relative distance), its
    // equilibria moved along their tangents, x + dx/dtheta dtheta, when the step is small (a
    // first-order predictor from the IFT; Newton then needs a step or two per load step).
    // Far away the tangent would overshoot into another branch: then its equilibria as they are.
    std::vector<mesh::Points> warm;
    if (const Kept* base = nearest(theta)) {
      warm = base->shapes;
      const double step = ((theta - base->theta).cwiseQuotient(base->theta)).cwiseAbs().maxCoeff();
      if (step <= 0.25)
        for (size_t k = 0; k < warm.size() && k < base->tangents.size(); ++k)
          for (int j = 0; j < parameters() && j < static_cast<int>(base->tangents[k].size()); ++j)
            warm[k] += (theta[j] - base->theta[j]) * base->tangents[k][j];
    }
    rs.warm_starts = &warm;
    std::filesystem::create_directories(dir_);
    RampResult r;
    try {
      r = tweezers_ramp(start_.surface, start_.reference, net, rs, dir_);
    } catch (const Error& err) {
      if (!quiet_) std::fprintf(stderr, "calibrate: ramp %d failed: %s\n", ramps_ + 1, err.what());
      ++ramps_;
      last_failure_ = err.what();
      return false;
    }
    ++ramps_;
    for (const auto& s : r.steps) newton_ += s.value("iterations", 0);
    const bool ok = r.converged && !r.interrupted;
    if (!ok) last_failure_ = "a load step is not a verified minimum";
    if (ok) {
      kept_.push_back({theta, r.shapes, r.tangents});
      if (kept_.size() > 4) kept_.erase(kept_.begin());
    }
    if (ok) {
      e = fill(theta, r, jacobian);  // a step that is not a minimum has no derivatives
      history_.push_back(e);
    }
    if (!quiet_) {
      std::string values;
      for (int j = 0; j < parameters(); ++j) {
        char b[64];
        std::snprintf(b, sizeof b, "  %s %.6g", core::to_string(which_[j]), theta[j]);
        values += b;
      }
      std::fprintf(stderr, "calibrate: ramp %2d%s%s, %s, %.1f s\n", ramps_, values.c_str(),
                   jacobian ? " (with the Jacobian)" : "", ok ? "verified" : "NOT converged",
                   since(t0));
    }
    return ok;
  }
  int ramps() const { return ramps_; }
  // Why the last ramp that failed did (empty if none did).
  const std::string& last_failure() const { return last_failure_; }
  // A converged evaluation at exactly theta with its Jacobian, if one was made.
  const Evaluation* find(const Eigen::VectorXd& theta) const {
    for (const Evaluation& e : history_)
      if (e.jacobian && e.theta == theta) return &e;
    return nullptr;
  }
  int newton_iterations() const { return newton_; }

 private:
  // The diameters and their derivatives per step, from the ramp; the transverse one as the
  // settings choose (the width or the paper's D_T).
  Evaluation fill(const Eigen::VectorXd& theta, const RampResult& r, bool jacobian) const {
    Evaluation e;
    e.theta = theta;
    const int n = static_cast<int>(r.curve.size()), m = parameters();
    const bool width = study_.settings.transverse == "width";
    e.axial.resize(n), e.transverse.resize(n);
    for (int k = 0; k < n; ++k) {
      e.force.push_back(r.curve[k].force_pN);
      e.axial[k] = r.curve[k].axial_um;
      e.transverse[k] = width ? r.steps[k].at("width_um").get<double>() : r.curve[k].transverse_um;
    }
    if (!jacobian) return e;
    e.jacobian = true;
    e.d_axial.setZero(n, m), e.d_transverse.setZero(n, m);
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < m; ++j) {
        const nlohmann::json& s = r.steps[k].at("sensitivities").at(study_.settings.parameters[j]);
        if (s.at("d_axial_um").is_null()) throw Error("calibrate: a ramp step is not a minimum");
        e.d_axial(k, j) = s.at("d_axial_um").get<double>();
        e.d_transverse(k, j) = s.at(width ? "d_width_um" : "d_transverse_um").get<double>();
      }
    return e;
  }

  const CalibrationStudy& study_;
  std::string dir_;
  bool quiet_;
  StartNetwork start_;
  core::Reference reference_;
  std::vector<core::ModelParameter> which_;
  RampSettings rs_;
  // The last converged ramps' equilibria and tangents dx/dtheta, for warm starts.
  struct Kept {
    Eigen::VectorXd theta;
    std::vector<mesh::Points> shapes;
    std::vector<std::vector<mesh::Points>> tangents;
  };
  const Kept* nearest(const Eigen::VectorXd& theta) const {
    const Kept* best = nullptr;
    double d = INFINITY;
    for (const Kept& k : kept_) {
      const double dk = (theta - k.theta).cwiseQuotient(k.theta).squaredNorm();
      if (dk < d) d = dk, best = &k;
    }
    return best;
  }
  std::vector<Kept> kept_;
  std::vector<Evaluation> history_;
  int ramps_ = 0, newton_ = 0;
  std::string last_failure_;
};

// The weighted residuals (D - D_exp)/sigma at the data points with error bars, then the priors'
// (theta - theta0)/s; with the evaluation's Jacobian, their derivatives.
struct Residuals {
  const std::vector<TweezersPoint>& data;
  Eigen::VectorXd theta0, prior_sd;
  int count() const {
    int c = 0;
    for (const auto& p : data)
      c += std::isfinite(p.axial_err_um) + std::isfinite(p.transverse_err_um);
    for (int j = 0; j < prior_sd.size(); ++j) c += prior_sd[j] > 0;
    return c;
  }
  void operator()(const Evaluation& e, Eigen::VectorXd& r, Eigen::MatrixXd* J) const {
    const int m = static_cast<int>(e.theta.size());
    r.resize(count());
    if (J) J->setZero(count(), m);
    int i = 0;
    auto add = [&](const Eigen::VectorXd& D, const Eigen::MatrixXd& dD, const Interpolant& t,
                   double value, double sigma) {
      if (!std::isfinite(sigma)) return;
      r[i] = ((1 - t.w) * D[t.k] + t.w * D[t.k + 1] - value) / sigma;
      if (J) J->row(i) = ((1 - t.w) * dD.row(t.k) + t.w * dD.row(t.k + 1)) / sigma;
      ++i;
    };
    for (const auto& p : data) {
      const Interpolant t = interpolant(e.force, p.force_pN);
      add(e.axial, e.d_axial, t, p.axial_um, p.axial_err_um);
      add(e.transverse, e.d_transverse, t, p.transverse_um, p.transverse_err_um);
    }
    for (int j = 0; j < prior_sd.size(); ++j)
      if (prior_sd[j] > 0) {
        r[i] = (e.theta[j] - theta0[j]) / prior_sd[j];
        if (J) (*J)(i, j) = 1 / prior_sd[j];
        ++i;
      }
  }
};

// Ceres' view of the ramps: one residual block over all fitted parameters, in coordinates u:
// u = ln theta for a parameter bounded below by 0 or more (its steps are then relative, as the
// parameters' effects are: a p of 7.5 or 40 nm, a ratio of 1.5 or 3), u = theta otherwise.
class RampCost : public ceres::CostFunction {
 public:
  RampCost(RampModel& model, const Residuals& residuals, Evaluation& last,
           std::vector<bool> logarithmic)
      : model_(model), residuals_(residuals), last_(last), log_(std::move(logarithmic)) {
    set_num_residuals(residuals.count());
    mutable_parameter_block_sizes()->push_back(model.parameters());
  }
  Eigen::VectorXd theta_of(const Eigen::VectorXd& u) const {
    Eigen::VectorXd t = u;
    for (int j = 0; j < t.size(); ++j)
      if (log_[j]) t[j] = std::exp(u[j]);
    return t;
  }
  Eigen::VectorXd coordinates_of(const Eigen::VectorXd& theta) const {
    Eigen::VectorXd u = theta;
    for (int j = 0; j < u.size(); ++j)
      if (log_[j]) u[j] = std::log(theta[j]);
    return u;
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const int m = model_.parameters();
    const Eigen::VectorXd theta = theta_of(Eigen::Map<const Eigen::VectorXd>(parameters[0], m));
    const bool want_j = jacobians && jacobians[0];
    // Ceres asks for the residuals at a trial point, then, if it is accepted, for the Jacobian
    // there: every ramp computes both (the IFT costs one factorization per step), so the second
    // call is free.
    if (!(last_.jacobian && last_.theta == theta)) {
      if (const Evaluation* seen = model_.find(theta)) {
        last_ = *seen;  // Ceres may come back to a point (e.g. after a rejected step)
      } else {
        Evaluation e;
        if (!model_.evaluate(theta, true, e)) return false;
        last_ = e;
      }
    }
    Eigen::VectorXd r;
    Eigen::MatrixXd J;
    residuals_(last_, r, want_j ? &J : nullptr);
    Eigen::Map<Eigen::VectorXd>(residuals, r.size()) = r;
    if (want_j) {
      for (int j = 0; j < m; ++j)
        if (log_[j]) J.col(j) *= theta[j];  // d theta / d ln theta
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          jacobians[0], J.rows(), m) = J;
    }
    return true;
  }

 private:
  RampModel& model_;
  const Residuals& residuals_;
  Evaluation& last_;
  std::vector<bool> log_;
};

struct Fit {
  Eigen::VectorXd theta;
  std::string message;
  bool converged = false;
  int iterations = 0;
};

// The statistical stop (calibrate.chi2_tolerance). At an accepted iterate the Gauss-Newton step
// delta = -(J^T J)^-1 J^T r, to the optimum of the linearized model, would lower chi2 by
//   r^T J (J^T J)^-1 J^T r = delta^T F delta,  F = J^T J the Fisher matrix,
// the step's squared length in standard deviations of the parameters (and the same in any
// coordinates, ln theta or theta). Below the tolerance the fit stops: what is left to gain is
// within the parameters' error bars by far. Ceres' relative tolerances alone kept it stepping
// on the spot there, the ramps' own errors (1e-4 relative) making chi2 rough at that scale.
class Chi2Stop : public ceres::IterationCallback {
 public:
  Chi2Stop(const RampModel& model, const Residuals& residuals, const RampCost& cost,
           const Eigen::VectorXd& u, double tolerance)
      : model_(model), residuals_(residuals), cost_(cost), u_(u), tolerance_(tolerance) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& it) override {
    if (it.iteration > 0 && !it.step_is_successful) return ceres::SOLVER_CONTINUE;
    const Evaluation* e = model_.find(cost_.theta_of(u_));  // u_: Ceres' current iterate
    if (!e) return ceres::SOLVER_CONTINUE;
    Eigen::VectorXd r;
    Eigen::MatrixXd J;
    residuals_(*e, r, &J);
    const Eigen::VectorXd g = J.transpose() * r;
    predicted_ = g.dot((J.transpose() * J).ldlt().solve(g));
    return predicted_ < tolerance_ ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }
  double predicted() const { return predicted_; }

 private:
  const RampModel& model_;
  const Residuals& residuals_;
  const RampCost& cost_;
  const Eigen::VectorXd& u_;
  double tolerance_;
  double predicted_ = INFINITY;
};

Fit fit_levenberg_marquardt(RampModel& model, const Residuals& residuals,
                            const CalibrationSettings& s, const Eigen::VectorXd& lo,
                            const Eigen::VectorXd& hi, Evaluation& last, bool quiet) {
  Fit f;
  f.theta = model.start_values();
  std::vector<bool> logarithmic;
  for (int j = 0; j < f.theta.size(); ++j) logarithmic.push_back(lo[j] >= 0 && f.theta[j] > 0);
  auto* cost = new RampCost(model, residuals, last, logarithmic);
  Eigen::VectorXd u = cost->coordinates_of(f.theta);
  ceres::Problem problem;
  problem.AddResidualBlock(cost, nullptr, u.data());
  for (int j = 0; j < u.size(); ++j) {
    const double l = logarithmic[j] ? std::log(lo[j]) : lo[j];  // ln 0 = -inf: no bound
    const double h = logarithmic[j] ? std::log(hi[j]) : hi[j];
    if (std::isfinite(l)) problem.SetParameterLowerBound(u.data(), j, l);
    if (std::isfinite(h)) problem.SetParameterUpperBound(u.data(), j, h);
  }
  ceres::Solver::Options o;
  o.minimizer_type = ceres::TRUST_REGION;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = s.max_iterations;
  o.function_tolerance = s.tolerance;
  o.parameter_tolerance = s.tolerance;
  o.gradient_tolerance = 1e-12;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  o.num_threads = 1;
  Chi2Stop stop(model, residuals, *cost, u, s.chi2_tolerance);
  if (s.chi2_tolerance > 0) {
    o.callbacks.push_back(&stop);
    o.update_state_every_iteration = true;  // u is the current iterate in the callback
  }
  ceres::Solver::Summary summary;
  ceres::Solve(o, &problem, &summary);
  f.theta = cost->theta_of(u);
  f.converged = summary.termination_type == ceres::CONVERGENCE ||
                summary.termination_type == ceres::USER_SUCCESS;
  f.message = summary.termination_type == ceres::USER_SUCCESS
                  ? "chi2 tolerance reached: the Gauss-Newton step would lower chi2 by " +
                        format_number(stop.predicted(), 3) +
                        " <= " + format_number(s.chi2_tolerance, 3)
                  : summary.message;
  f.iterations = static_cast<int>(summary.iterations.size()) - 1;
  if (!quiet)
    std::fprintf(stderr, "calibrate: Levenberg-Marquardt (Ceres): %s; chi2 %.6g -> %.6g\n",
                 f.message.c_str(), 2 * summary.initial_cost, 2 * summary.final_cost);
  return f;
}

Fit fit_bobyqa(RampModel& model, const Residuals& residuals, const CalibrationSettings& s,
               const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, bool quiet) {
  const int m = model.parameters();
  Fit f;
  f.theta = model.start_values();
  nlopt::opt opt(nlopt::LN_BOBYQA, m);
  std::vector<double> l(lo.data(), lo.data() + m), u(hi.data(), hi.data() + m);
  for (double& v : u)
    if (!std::isfinite(v)) v = HUGE_VAL;
  opt.set_lower_bounds(l);
  opt.set_upper_bounds(u);
  std::vector<double> step(m);
  for (int j = 0; j < m; ++j) step[j] = 0.1 * std::abs(f.theta[j]);
  opt.set_initial_step(step);
  opt.set_xtol_rel(s.tolerance);
  opt.set_ftol_rel(s.tolerance);
  opt.set_maxeval(10 * s.max_iterations);
  struct Data {
    RampModel& model;
    const Residuals& residuals;
  } data{model, residuals};
  opt.set_min_objective(
      [](unsigned n, const double* x, double*, void* d) {
        auto& dd = *static_cast<Data*>(d);
        Evaluation e;
        if (!dd.model.evaluate(Eigen::Map<const Eigen::VectorXd>(x, n), false, e)) return HUGE_VAL;
        Eigen::VectorXd r;
        dd.residuals(e, r, nullptr);
        return r.squaredNorm();
      },
      &data);
  std::vector<double> x(f.theta.data(), f.theta.data() + m);
  double chi2 = 0;
  try {
    const nlopt::result res = opt.optimize(x, chi2);
    f.converged = res == nlopt::XTOL_REACHED || res == nlopt::FTOL_REACHED;
    f.message = res == nlopt::MAXEVAL_REACHED ? "the ramp budget ran out" : "tolerance reached";
  } catch (const std::exception& e) {
    f.message = std::string("NLopt: ") + e.what();
  }
  f.theta = Eigen::Map<Eigen::VectorXd>(x.data(), m);
  f.iterations = opt.get_numevals();
  if (!quiet)
    std::fprintf(stderr, "calibrate: BOBYQA (NLopt): %s; chi2 %.6g\n", f.message.c_str(), chi2);
  return f;
}

// How well a curve matches a data set: mean relative errors and points within the bars.
nlohmann::json agreement(const Evaluation& e, const std::vector<TweezersPoint>& data,
                         const Eigen::MatrixXd& cov) {
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  double ra = 0, rt = 0;
  int n = 0, wa = 0, wt = 0, ba = 0, bt = 0;
  nlohmann::json points = nlohmann::json::array();
  for (const auto& p : data) {
    if (p.force_pN > e.force.back() + 1e-9) continue;
    const Interpolant t = interpolant(e.force, p.force_pN);
    auto at = [&](const Eigen::VectorXd& D) { return (1 - t.w) * D[t.k] + t.w * D[t.k + 1]; };
    auto sd = [&](const Eigen::MatrixXd& dD) {
      const Eigen::RowVectorXd g = (1 - t.w) * dD.row(t.k) + t.w * dD.row(t.k + 1);
      return std::sqrt(std::max(0.0, (g * cov * g.transpose())(0, 0)));
    };
    const double a = at(e.axial), tr = at(e.transverse);
    ra += std::abs(a - p.axial_um) / p.axial_um;
    rt += std::abs(tr - p.transverse_um) / p.transverse_um;
    ++n;
    if (std::isfinite(p.axial_err_um)) ++ba, wa += std::abs(a - p.axial_um) <= p.axial_err_um;
    if (std::isfinite(p.transverse_err_um))
      ++bt, wt += std::abs(tr - p.transverse_um) <= p.transverse_err_um;
    points.push_back({{"force_pN", p.force_pN},
                      {"axial_um", a},
                      {"axial_sd_um", sd(e.d_axial)},
                      {"axial_exp_um", p.axial_um},
                      {"axial_err_um", number(p.axial_err_um)},
                      {"transverse_um", tr},
                      {"transverse_sd_um", sd(e.d_transverse)},
                      {"transverse_exp_um", p.transverse_um},
                      {"transverse_err_um", number(p.transverse_err_um)}});
  }
  return {{"mean_rel_err_axial", n ? ra / n : NAN},
          {"mean_rel_err_transverse", n ? rt / n : NAN},
          {"within_bars_axial", wa},
          {"within_bars_transverse", wt},
          {"points_with_bars_axial", ba},
          {"points_with_bars_transverse", bt},
          {"points", n},
          {"comparison", points}};
}

// The fitted curve per load step, with the standard deviations the covariance gives.
std::vector<CalibratedPoint> fitted_curve(const Evaluation& e, const Eigen::MatrixXd& cov) {
  std::vector<CalibratedPoint> curve;
  for (size_t k = 0; k < e.force.size(); ++k) {
    const Eigen::RowVectorXd ga = e.d_axial.row(k), gt = e.d_transverse.row(k);
    curve.push_back({e.force[k], e.axial[k], std::sqrt((ga * cov * ga.transpose())(0, 0)),
                     e.transverse[k], std::sqrt((gt * cov * gt.transpose())(0, 0))});
  }
  return curve;
}

// The fits on coarser networks first (calibrate.presolve_levels), each a calibration of its own
// into out/presolve_level<L>, started at the last one's optimum. Returns the start for the
// scene's network; `log` gets one entry per level.
core::Parameters presolved_start(const CalibrationStudy& study, const std::string& out, bool quiet,
                                 const GivenStart* given, nlohmann::json& log) {
  const CalibrationSettings& s = study.settings;
  core::Parameters start = study.parameters;
  double last = 0;
  for (const double level : s.presolve_levels) {
    if (given || !study.network.generated())
      throw Error("calibrate.presolve_levels: the coarser networks are generated; this one is " +
                  (given ? given->name : study.network.describe()));
    if (level != std::floor(level) || level < 1 || level >= study.network.level || level <= last)
      throw Error("calibrate.presolve_levels: " + format_number(level) +
                  " is not a whole level above the last one and below the network's (" +
                  std::to_string(study.network.level) + ")");
    last = level;
  }
  for (const double level : s.presolve_levels) {
    CalibrationStudy coarse = study;
    coarse.network.level = static_cast<int>(level);
    coarse.network.vertices = 10 * (1 << (2 * coarse.network.level)) + 2;
    coarse.network.coarse_grain = true;
    coarse.parameters = start;
    coarse.settings.presolve_levels.clear();
    coarse.settings.heldout.clear();
    coarse.settings.plot = false;
    const std::string dir = out + "/presolve_level" + std::to_string(coarse.network.level);
    if (!quiet)
      std::fprintf(stderr, "calibrate: presolve on the %s\n", coarse.network.describe().c_str());
    CalibrationResult r;
    try {
      r = run_calibration(coarse, dir, quiet);
    } catch (const Error& e) {
      throw Error("calibrate.presolve_levels: on the " + coarse.network.describe() + ": " +
                  e.what());
    }
    for (const std::string& name : s.parameters)
      core::set_value(start, *core::model_parameter_from_string(name),
                      r.summary["parameters"][name]["value"].get<double>());
    log.push_back({{"level", coarse.network.level},
                   {"network", coarse.network.describe()},
                   {"parameters", r.summary["parameters"]},
                   {"chi2", r.summary["chi2"]},
                   {"converged", r.converged},
                   {"ramps", r.summary["ramps"]},
                   {"wall_s", r.summary["wall_s"]}});
  }
  return start;
}

}  // namespace

CalibrationResult run_calibration(const CalibrationStudy& study, const std::string& out, bool quiet,
                                  const GivenStart* given) {
  const auto t0 = Clock::now();
  const CalibrationSettings& s = study.settings;
  check_settings(calibration_settings(), s, "calibrate.");
  const int m = static_cast<int>(s.parameters.size());
  if (m == 0) throw Error("calibrate.parameters: nothing to fit");
  auto check_size = [&](const std::vector<double>& v, const char* key) {
    if (!v.empty() && static_cast<int>(v.size()) != m)
      throw Error(std::string("calibrate.") + key + ": " + std::to_string(v.size()) +
                  " values for " + std::to_string(m) + " parameters");
  };
  check_size(s.lower, "lower"), check_size(s.upper, "upper"), check_size(s.prior_sd, "prior_sd");
  if (s.experiment.empty()) throw Error("calibrate.experiment: no data to fit");
  const std::vector<TweezersPoint> data = read_tweezers_csv(s.experiment);
  const std::vector<TweezersPoint> heldout =
      s.heldout.empty() ? std::vector<TweezersPoint>{} : read_tweezers_csv(s.heldout);
  double force_max = 0;
  for (const auto& p : data) force_max = std::max(force_max, p.force_pN);
  for (const auto& p : heldout) force_max = std::max(force_max, p.force_pN);
  if (!(force_max > 0)) throw Error(s.experiment + ": no point at a positive force");

  nlohmann::json presolve = nlohmann::json::array();
  CalibrationStudy fine = study;  // started at the coarser networks' optimum, if any
  fine.parameters = presolved_start(study, out, quiet, given, presolve);
  RampModel model(fine, out + "/ramp", force_max, quiet, given);
  Eigen::VectorXd lo = Eigen::VectorXd::Zero(m),
                  hi = Eigen::VectorXd::Constant(m, std::numeric_limits<double>::infinity());
  for (int j = 0; j < m; ++j) {
    if (!s.lower.empty()) lo[j] = s.lower[j];
    if (!s.upper.empty()) hi[j] = s.upper[j];
    const double v = model.start_values()[j];
    if (!(lo[j] <= v && v <= hi[j]))
      throw Error("calibrate: the start " + s.parameters[j] + " = " + std::to_string(v) +
                  " is outside its bounds");
  }
  // The priors are about the scene's start, also where the coarser networks moved it.
  Eigen::VectorXd prior_centre(m);
  for (int j = 0; j < m; ++j)
    prior_centre[j] =
        core::value_of(study.parameters, *core::model_parameter_from_string(s.parameters[j]));
  const Residuals residuals{data, prior_centre,
                            s.prior_sd.empty()
                                ? Eigen::VectorXd()
                                : Eigen::Map<const Eigen::VectorXd>(s.prior_sd.data(), m)};
  if (!quiet)
    std::fprintf(stderr, "calibrate: %d parameters to %d residuals (%s), ramps to %g pN\n", m,
                 residuals.count(), s.experiment.c_str(), force_max);
  Evaluation last;
  const Fit f = s.method == "bobyqa"
                    ? fit_bobyqa(model, residuals, s, lo, hi, quiet)
                    : fit_levenberg_marquardt(model, residuals, s, lo, hi, last, quiet);
  // The Jacobian at the fit: the one taken there, else one more ramp.
  if (const Evaluation* e = model.find(f.theta))
    last = *e;
  else if (!model.evaluate(f.theta, true, last))
    throw Error("calibrate: no ramp converged near the fitted parameters (" +
                std::to_string(model.ramps()) +
                " ramps; the last failure: " + model.last_failure() + ")");
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  residuals(last, r, &J);
  // Laplace / Fisher: F = J^T J in the weighted residuals (priors included), cov = F^-1.
  const Eigen::MatrixXd F = J.transpose() * J;
  const Eigen::MatrixXd cov = F.ldlt().solve(Eigen::MatrixXd::Identity(m, m));
  const Eigen::VectorXd sd = cov.diagonal().cwiseMax(0).cwiseSqrt();
  // The Fisher matrix in relative coordinates (d theta / theta): which combinations are
  // determined, as relative standard deviations 1/sqrt(eigenvalue) along each direction.
  const Eigen::MatrixXd D = f.theta.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(D * F * D);

  nlohmann::json params = nlohmann::json::object(), dirs = nlohmann::json::array(),
                 corr = nlohmann::json::array();
  for (int j = 0; j < m; ++j) {
    const auto w = *core::model_parameter_from_string(s.parameters[j]);
    params[s.parameters[j]] = {{"value", f.theta[j]},
                               {"sd", sd[j]},
                               {"start", model.start_values()[j]},
                               {"unit", core::unit_of(w)},
                               {"lower", lo[j]},
                               {"upper", std::isfinite(hi[j]) ? nlohmann::json(hi[j]) : nullptr}};
    std::vector<double> row;
    for (int k = 0; k < m; ++k) row.push_back(cov(j, k) / (sd[j] * sd[k]));
    corr.push_back(row);
  }
  for (int k = 0; k < m; ++k) {
    const double lambda = eig.eigenvalues()[k];
    std::vector<double> v(eig.eigenvectors().col(k).data(), eig.eigenvectors().col(k).data() + m);
    dirs.push_back({{"eigenvalue", lambda},
                    {"relative_sd", lambda > 0 ? 1 / std::sqrt(lambda) : INFINITY},
                    {"direction", v}});
  }
  nlohmann::json j = {{"method", s.method},
                      {"transverse", s.transverse},
                      {"message", f.message},
                      {"converged", f.converged},
                      {"iterations", f.iterations},
                      {"parameter_names", s.parameters},
                      {"parameters", params},
                      {"correlation", corr},
                      {"fisher_relative", dirs},
                      {"chi2", r.squaredNorm()},
                      {"residuals", r.size()},
                      {"fit", agreement(last, data, cov)},
                      {"ramps", model.ramps()},
                      {"newton_iterations", model.newton_iterations()},
                      {"experiment", s.experiment},
                      {"network", given ? given->name : study.network.describe()},
                      {"stopping", study.stopping.to_json()},
                      {"wall_s", since(t0)}};
  if (!presolve.empty()) j["presolve"] = presolve;
  if (!heldout.empty()) {
    j["heldout"] = agreement(last, heldout, cov);
    j["heldout_file"] = s.heldout;
  }
  if (!study.scene.empty()) j["scene"] = study.scene;
  write_atomically(out + "/calibration.json", [&](std::ostream& os) { os << j.dump(2) << '\n'; });
  std::vector<CalibratedPoint> curve = fitted_curve(last, cov);
  write_atomically(out + "/calibration.csv", [&](std::ostream& os) {
    os << "force_pN,axial_um,axial_sd_um,transverse_um,transverse_sd_um\n";
    for (const CalibratedPoint& p : curve) {
      char line[200];
      std::snprintf(line, sizeof line, "%.10g,%.10g,%.6g,%.10g,%.6g\n", p.force_pN, p.axial_um,
                    p.axial_sd_um, p.transverse_um, p.transverse_sd_um);
      os << line;
    }
  });
  if (!quiet) {
    for (int k = 0; k < m; ++k)
      std::fprintf(stderr, "calibrate: %s = %.6g +- %.3g %s\n", s.parameters[k].c_str(), f.theta[k],
                   sd[k], core::unit_of(*core::model_parameter_from_string(s.parameters[k])));
    std::fprintf(stderr, "calibrate: %d ramps, %.1f s; wrote %s/calibration.json\n", model.ramps(),
                 since(t0), out.c_str());
  }
  return {j, f.converged, std::move(curve)};
}

}  // namespace erythro::studies
