#include "studies/tweezers.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "base/atomic_file.hpp"
#include "base/error.hpp"
#include "core/parameter_derivatives.hpp"
#include "mesh/io.hpp"
#include "minimizers/sensitivity.hpp"
#include "studies/checkpoint.hpp"
#include "studies/interrupt.hpp"
#include "studies/observables.hpp"

namespace erythro::studies {

namespace {
// The vertices the diameters are measured between: the outermost loaded ones along x, the one
// farthest from the axis through the centre of mass, and the outermost along the width's
// direction w (below).
struct Extremes {
  int x_plus = -1, x_minus = -1, radial = 0, w_max = 0, w_min = 0;
  Eigen::Vector3d centre;
  Eigen::Matrix2d C;     // second moments of (y, z) about the centre
  Eigen::Vector2d w, t;  // C's eigenvectors: the width's direction, the thickness's
  double lambda_w = 0, lambda_t = 0;
};
Extremes extremes(const mesh::Points& x, const std::vector<core::PointLoad>& loads) {
  Extremes e;
  for (const auto& l : loads) {
    const int v = l.vertex;
    if (l.force.x() > 0 && (e.x_plus < 0 || x(0, v) > x(0, e.x_plus))) e.x_plus = v;     // N+
    if (l.force.x() < 0 && (e.x_minus < 0 || x(0, v) < x(0, e.x_minus))) e.x_minus = v;  // N-
  }
  e.centre = x.rowwise().mean();
  const Eigen::Matrix2Xd r = x.bottomRows<2>().colwise() - e.centre.tail<2>();
  // The loads leave the rotation about x free, so the width is measured in the cell's own frame:
  // across the stretch along the cell's larger principal axis in the y-z plane (the disc's
  // plane; the smaller is its axis, the microscope's optical axis).
  e.C = r * r.transpose() / static_cast<double>(x.cols());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(e.C);
  e.t = eig.eigenvectors().col(0), e.w = eig.eigenvectors().col(1);
  e.lambda_t = eig.eigenvalues()[0], e.lambda_w = eig.eigenvalues()[1];
  double r2 = -1, hi = -1e300, lo = 1e300;
  for (int v = 0; v < x.cols(); ++v) {
    if (r.col(v).squaredNorm() > r2) r2 = r.col(v).squaredNorm(), e.radial = v;
    const double s = e.w.dot(r.col(v));
    if (s > hi) hi = s, e.w_max = v;
    if (s < lo) lo = s, e.w_min = v;
  }
  return e;
}
}  // namespace

Diameters tweezers_diameters(const mesh::Points& x, const std::vector<core::PointLoad>& loads) {
  const Extremes e = extremes(x, loads);
  const double axial = e.x_plus < 0 || e.x_minus < 0 ? 0 : x(0, e.x_plus) - x(0, e.x_minus);
  const Eigen::Vector2d r = x.col(e.radial).tail<2>() - e.centre.tail<2>();
  const double width = e.w.dot(x.col(e.w_max).tail<2>() - x.col(e.w_min).tail<2>());
  return {std::abs(axial) * 1e-3, 2 * r.norm() * 1e-3, width * 1e-3};
}

Diameters tweezers_diameters_derivative(const mesh::Points& x,
                                        const std::vector<core::PointLoad>& loads,
                                        const mesh::Points& dx) {
  const Extremes e = extremes(x, loads);
  Diameters d;
  if (e.x_plus >= 0 && e.x_minus >= 0) {
    const double axial = x(0, e.x_plus) - x(0, e.x_minus);
    d.axial_um = (axial < 0 ? -1 : 1) * (dx(0, e.x_plus) - dx(0, e.x_minus)) * 1e-3;
  }
  // D_T = 2 |r|, r = (y, z)_radial - centre: dD_T = 2 r . dr / |r|, the centre moving by the mean.
  const Eigen::Vector2d r = x.col(e.radial).tail<2>() - e.centre.tail<2>();
  const Eigen::Vector3d dc = dx.rowwise().mean();
  const Eigen::Vector2d dr = dx.col(e.radial).tail<2>() - dc.tail<2>();
  if (r.norm() > 0) d.transverse_um = 2 * r.dot(dr) / r.norm() * 1e-3;
  // The width w . (r_max - r_min): the pair moves, and w turns with the second moments,
  // dw = (t . dC w) / (lambda_w - lambda_t) t (first-order perturbation of an eigenvector).
  const Eigen::Matrix2Xd rr = x.bottomRows<2>().colwise() - e.centre.tail<2>();
  const Eigen::Matrix2Xd dr_all = dx.bottomRows<2>().colwise() - dc.tail<2>();
  const Eigen::Matrix2d dC =
      (dr_all * rr.transpose() + rr * dr_all.transpose()) / static_cast<double>(x.cols());
  const Eigen::Vector2d dw = (e.t.dot(dC * e.w) / (e.lambda_w - e.lambda_t)) * e.t;
  const Eigen::Vector2d span = x.col(e.w_max).tail<2>() - x.col(e.w_min).tail<2>();
  const Eigen::Vector2d dspan = dx.col(e.w_max).tail<2>() - dx.col(e.w_min).tail<2>();
  d.width_um = (e.w.dot(dspan) + dw.dot(span)) * 1e-3;
  return d;
}

namespace {

nlohmann::json flat_json(const mesh::Points& x) {
  return std::vector<double>(x.data(), x.data() + x.size());
}

mesh::Points points_from_json(const nlohmann::json& j, Eigen::Index vertices,
                              const std::string& checkpoint) {
  const std::vector<double> v = j.get<std::vector<double>>();
  if (static_cast<Eigen::Index>(v.size()) != 3 * vertices)
    throw Error(checkpoint + ": the checkpoint has " + std::to_string(v.size() / 3) +
                " junctions, the network " + std::to_string(vertices));
  mesh::Points x = Eigen::Map<const mesh::Points>(v.data(), 3, vertices);
  if (!x.allFinite()) throw Error(checkpoint + ": the checkpoint holds non-finite positions");
  return x;
}

const char* kSensitivityHeader =
    "force_pN,parameter,value,d_axial_um,d_transverse_um,d_width_um,solve_residual\n";

// The sensitivities at one load step: the IFT at x, one factorization for every parameter;
// NaN where x is not a verified minimum. As rows of sensitivities.csv, and as the step's JSON
// {"<parameter>": {"d_axial_um", "d_transverse_um", "d_width_um", "solve_residual"}}.
struct StepSensitivities {
  std::string rows;
  nlohmann::json json = nlohmann::json::object();
  std::vector<mesh::Points> dx;  // per parameter, per unit of its flag (verified minima only)
};
StepSensitivities sensitivities_at(const core::Energy& energy, const mesh::Points& reference,
                                   const mesh::Points& x, const std::vector<core::PointLoad>& unit,
                                   double F, const std::vector<SensitivityParameter>& which,
                                   bool minimum, minimizers::EquilibriumSensitivity& ift,
                                   const minimizers::HessianFactor* certified) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (minimum) ift.prepare(minimizers::EnergyProblem(energy), minimizers::flat(x), certified);
  StepSensitivities out;
  for (const SensitivityParameter& s : which) {
    Diameters d{nan, nan, nan};
    double residual = nan;
    if (minimum) {
      const mesh::Points dg = flag_derivative(energy, reference, x, unit, s).gradient;
      const auto sol = ift.solve(minimizers::flat(dg));
      out.dx.push_back(minimizers::points(sol.dx));
      d = tweezers_diameters_derivative(x, unit, out.dx.back());
      residual = sol.residual;
    }
    char line[320];
    std::snprintf(line, sizeof line, "%.10g,%s,%.10g,%.10g,%.10g,%.10g,%.3g\n", F, s.name.c_str(),
                  s.name == "force" ? F : s.value, d.axial_um, d.transverse_um, d.width_um,
                  residual);
    out.rows += line;
    auto number = [](double v) { return std::isnan(v) ? nlohmann::json() : nlohmann::json(v); };
    out.json[s.name] = {{"d_axial_um", number(d.axial_um)},
                        {"d_transverse_um", number(d.transverse_um)},
                        {"d_width_um", number(d.width_um)},
                        {"solve_residual", number(residual)}};
  }
  return out;
}

}  // namespace

std::vector<std::string> sensitivity_names() {
  std::vector<std::string> names = core::model_parameter_names();
  names.push_back("force");
  return names;
}

core::ParameterDerivative flag_derivative(const core::Energy& energy, const mesh::Points& reference,
                                          const mesh::Points& x,
                                          const std::vector<core::PointLoad>& unit_loads,
                                          const SensitivityParameter& s) {
  core::ParameterDerivative d{{}, mesh::Points::Zero(3, x.cols())};
  if (s.name == "force")
    for (const auto& l : unit_loads) {  // d(-F u . x)/dF
      d.gradient.col(l.vertex) -= l.force;
      d.energy.value[static_cast<int>(core::Term::load)] -= l.force.dot(x.col(l.vertex));
    }
  for (const auto& [m, factor] : s.chain) {
    const core::ParameterDerivative part = core::parameter_derivative(energy, reference, x, m);
    for (int t = 0; t < core::kNumTerms; ++t) d.energy.value[t] += factor * part.energy.value[t];
    d.gradient += factor * part.gradient;
  }
  return d;
}

// The chain of the coarse-graining by central differences: it is linear in every parameter but
// theta0 and L0, whose maps are smooth.
std::vector<SensitivityParameter> sensitivity_parameters(const std::vector<std::string>& names,
                                                         const core::Parameters& flags,
                                                         bool coarse_grain, double mean_link_nm) {
  std::vector<SensitivityParameter> out;
  for (const std::string& name : names) {
    const auto m = core::model_parameter_from_string(name);
    if (!m) {
      out.push_back({name, 0, {}});  // the force
      continue;
    }
    SensitivityParameter s{name, core::value_of(flags, *m), {}};
    if (!coarse_grain || core::is_integer(*m)) {
      s.chain.push_back({*m, 1.0});
      out.push_back(s);
      continue;
    }
    const double h = 1e-6 * std::max(1.0, std::abs(s.value));
    core::Parameters plus = flags, minus = flags;
    core::set_value(plus, *m, s.value + h);
    core::set_value(minus, *m, s.value - h);
    const core::Parameters a = plus.coarse_grained(mean_link_nm),
                           b = minus.coarse_grained(mean_link_nm);
    for (const std::string& other : core::model_parameter_names()) {
      const auto n = *core::model_parameter_from_string(other);
      // An unset FENE k is not a coordinate of its own: it follows p, L0 and lmax_ratio.
      if (n == core::ModelParameter::fene_k && !a.fene_k_pN_per_nm) continue;
      const double va = core::value_of(a, n), vb = core::value_of(b, n);
      // A parameter the map leaves alone may still differ by rounding.
      if (std::abs(va - vb) > 1e-12 * std::max(std::abs(va), std::abs(vb)))
        s.chain.push_back({n, (va - vb) / (2 * h)});
    }
    out.push_back(s);
  }
  return out;
}

RampResult tweezers_ramp(const mesh::Surface& start, const mesh::Points& reference,
                         const core::Parameters& params, const RampSettings& rs,
                         const std::string& dir, bool resume, const nlohmann::json& fingerprint) {
  // The loaded vertices are chosen once, at the start (the 5% at each end along x).
  const std::vector<core::PointLoad> unit = core::tweezers_loads(start.x, 1.0);
  const Eigen::Index n = start.x.cols();
  const std::string checkpoint = dir + "/tweezers.checkpoint";
  mesh::Points x = start.x;
  minimizers::Newton newton;  // one solver: its symbolic factorization serves every step
  const std::string header =
      "step,force_pN,axial_um,axial_um_err,transverse_um,transverse_um_err,energy_pN_nm,"
      "energy_pN_nm_err,residual_rms_pN,residual_max_pN,iterations,wall_s,stop_reason,minimum,"
      "lowest_eigenvalue_pN_per_nm\n";
  std::string rows;       // one per step done
  std::string sens_rows;  // sensitivities.csv, those of the steps done
  minimizers::EquilibriumSensitivity ift;
  RampResult out;
  out.steps = nlohmann::json::array();
  int first = 0;
  if (resume && std::filesystem::exists(checkpoint)) {
    nlohmann::json j;
    try {
      std::ifstream in(checkpoint);
      j = nlohmann::json::parse(in);
      require_same_settings(checkpoint, j.at("fingerprint"), fingerprint);
      first = j.at("steps_done").get<int>();
      if (first < 1 || first > rs.steps + 1 || j.at("steps").size() != static_cast<size_t>(first))
        throw Error(checkpoint + ": corrupt checkpoint (steps_done)");
      x = points_from_json(j.at("x"), n, checkpoint);
      rows = j.at("csv_rows").get<std::string>();
      sens_rows = j.value("sensitivity_rows", std::string());
      out.steps = j.at("steps");
      for (const auto& s : j.at("snapshots"))
        out.snapshots[s.at("force_pN").get<double>()] = points_from_json(s.at("x"), n, checkpoint);
      // The Newton solver's preconditioner, so that the steps to come are those of the
      // uninterrupted ramp, bit for bit (minimizers/newton.hpp).
      const nlohmann::json& pc = j.at("preconditioner");
      if (!pc.is_null()) {
        minimizers::Newton::Preconditioner p;
        p.at = minimizers::flat(points_from_json(pc.at("at"), n, checkpoint));
        p.shift = pc.at("shift").get<double>();
        p.kind = pc.at("kind").get<std::string>() == "convex" ? core::HessianKind::convex
                                                              : core::HessianKind::exact;
        p.positive_part = pc.at("positive_part").get<bool>();
        const core::Energy energy(start.topology, params, reference, unit);
        newton.restore(minimizers::EnergyProblem(energy), p);
      }
      for (const auto& s : out.steps) {
        out.curve.push_back({s.at("force_pN").get<double>(), s.at("axial_um").get<double>(),
                             s.value("axial_um_err", 0.0), s.at("transverse_um").get<double>(),
                             s.value("transverse_um_err", 0.0)});
        out.converged = out.converged && s.at("converged").get<bool>();
      }
    } catch (const nlohmann::json::exception& e) {
      throw Error(checkpoint + ": corrupt checkpoint (" + e.what() + ")");
    }
    out.resumed_steps = first;
    if (rs.progress)
      std::fprintf(stderr, "%sresuming %s after load step %d of %d (F = %g pN)\n", rs.label.c_str(),
                   checkpoint.c_str(), first - 1, rs.steps,
                   rs.force_max_pN * (first - 1) / rs.steps);
  }
  RelaxSettings relax_settings = rs.relax;
  relax_settings.stop = interrupted;  // a long Newton step need not run to its end
  for (int k = first; k <= rs.steps; ++k) {
    if (interrupted()) {
      out.interrupted = true;
      break;
    }
    const double F = rs.force_max_pN * k / rs.steps;
    std::vector<core::PointLoad> loads = unit;
    for (auto& l : loads) l.force *= F;
    const core::Energy energy(start.topology, params, reference, loads);
    if (rs.warm_starts && k < static_cast<int>(rs.warm_starts->size())) {
      const mesh::Points& w = (*rs.warm_starts)[k];
      if (w.cols() == n && energy.evaluate(w).feasible) x = w;
    }
    // Every step reports the ramp's observables with their error estimates (studies/observables).
    const CellGoal goal(energy, CellGoal::Set::tweezers, unit);
    relax_settings.goal = &goal;
    minimizers::Report r;
    try {
      r = relax(energy, x, relax_settings, &newton);
    } catch (const RelaxStopped&) {
      out.interrupted = true;  // x is still the last step's shape
      break;
    }
    out.converged = out.converged && minimizers::converged(r);
    const Diameters d = tweezers_diameters(x, unit);
    auto err = [&](const std::string& name) {
      for (const auto& e : r.estimates)
        if (e.name == name) return e.error;
      return std::numeric_limits<double>::quiet_NaN();
    };
    out.curve.push_back({F, d.axial_um, std::abs(err("axial_um")), d.transverse_um,
                         std::abs(err("transverse_um"))});
    char line[640];
    std::snprintf(line, sizeof line,
                  "%d,%.10g,%.10g,%.3g,%.10g,%.3g,%.12g,%.3g,%.6g,%.6g,%d,%.6g,%s,%s,%.6g\n", k, F,
                  d.axial_um, err("axial_um"), d.transverse_um, err("transverse_um"), r.energy,
                  err("energy_pN_nm"), r.residual_rms_pN, r.residual_max_pN, r.iterations, r.wall_s,
                  minimizers::to_string(r.stop), minimizers::to_string(r.minimum),
                  r.lowest_eigenvalue);
    rows += line;
    nlohmann::json j = relax_summary(energy, x, r);
    if (j["self_intersecting"].get<bool>()) {
      // Not a cell shape (Eq. 1 does not see self-contact): the ramp does not count as converged.
      out.converged = false;
      std::fprintf(stderr, "%sF = %g pN: the shape is not a cell: %s\n", rs.label.c_str(), F,
                   j["self_intersection"].get<std::string>().c_str());
    }
    j.erase("parameters");
    j["step"] = k;
    j["force_pN"] = F;
    j["axial_um"] = d.axial_um;
    j["transverse_um"] = d.transverse_um;
    j["width_um"] = d.width_um;
    if (!rs.sensitivities.empty()) {
      const StepSensitivities s = sensitivities_at(energy, reference, x, unit, F, rs.sensitivities,
                                                   r.minimum == minimizers::Minimum::verified, ift,
                                                   newton.certified_factor(minimizers::flat(x)));
      sens_rows += s.rows;
      j["sensitivities"] = s.json;
      if (rs.keep_shapes) out.tangents.push_back(s.dx);
      write_atomically(dir + "/sensitivities.csv",
                       [&](std::ostream& os) { os << kSensitivityHeader << sens_rows; });
    }
    out.steps.push_back(j);
    if (rs.keep_shapes) out.shapes.push_back(x);
    // After every step, so that an interrupted ramp leaves the steps done.
    write_atomically(dir + "/tweezers.csv", [&](std::ostream& os) { os << header << rows; });
    for (double snap : rs.snapshots_pN)
      if (std::abs(snap - F) <= 1e-9 * std::max(1.0, rs.force_max_pN)) {
        out.snapshots[snap] = x;
        mesh::Points g;
        energy.evaluate(x, &g);
        const mesh::Points force = -g;
        char name[64];
        std::snprintf(name, sizeof name, "/stretch_%gpN.vtp", F);
        mesh::write_vtp(dir + name, {start.topology, x},
                        {{"force_pN", 3, {force.data(), force.data() + force.size()}}});
      }
    // Last: a checkpoint refers only to outputs already written.
    nlohmann::json snapshots = nlohmann::json::array();
    for (const auto& [f, xs] : out.snapshots)
      snapshots.push_back({{"force_pN", f}, {"x", flat_json(xs)}});
    nlohmann::json preconditioner;  // null: none (L-BFGS and FIRE keep no state across steps)
    if (const minimizers::Newton::Preconditioner p = newton.preconditioner(); p.at.size() > 0)
      preconditioner = {{"at", flat_json(minimizers::points(p.at))},
                        {"shift", p.shift},
                        {"kind", p.kind == core::HessianKind::convex ? "convex" : "exact"},
                        {"positive_part", p.positive_part}};
    const nlohmann::json c = {{"fingerprint", fingerprint}, {"steps_done", k + 1},
                              {"csv_rows", rows},           {"sensitivity_rows", sens_rows},
                              {"steps", out.steps},         {"x", flat_json(x)},
                              {"snapshots", snapshots},     {"preconditioner", preconditioner}};
    write_atomically(checkpoint, [&](std::ostream& os) { os << c.dump() << '\n'; });
    if (rs.progress)
      std::fprintf(stderr,
                   "%sF = %7.2f pN  axial %.4f +- %.1e um  transverse %.4f +- %.1e um  %s, %s "
                   "minimum (lowest eigenvalue %.2e pN/nm), %d iterations, %.2f s\n",
                   rs.label.c_str(), F, d.axial_um, std::abs(err("axial_um")), d.transverse_um,
                   std::abs(err("transverse_um")), minimizers::to_string(r.stop),
                   minimizers::to_string(r.minimum), r.lowest_eigenvalue, r.iterations, r.wall_s);
  }
  // A resumed ramp that had nothing left to do still leaves its CSV.
  write_atomically(dir + "/tweezers.csv", [&](std::ostream& os) { os << header << rows; });
  return out;
}

nlohmann::json compare_with_experiment(const std::vector<TweezersPoint>& curve,
                                       const std::vector<TweezersPoint>& experiment,
                                       const std::string& experiment_file, const std::string& dir,
                                       bool print) {
  const std::vector<Comparison> cmp = compare(curve, experiment);
  std::ostringstream ec;
  ec << "force_pN,axial_exp_um,axial_err_um,axial_model_um,axial_diff_um,transverse_exp_um,"
        "transverse_err_um,transverse_model_um,transverse_diff_um\n";
  double sa = 0, st = 0, ra = 0, rt = 0;
  int within_a = 0, within_t = 0;
  nlohmann::json points = nlohmann::json::array();
  if (print)
    std::fprintf(stderr,
                 "against %s\n  F (pN)   axial exp / model (um)     transverse exp / model (um)\n",
                 experiment_file.c_str());
  for (const Comparison& c : cmp) {
    const TweezersPoint& e = c.experiment;
    const double da = c.axial_model_um - e.axial_um, dt = c.transverse_model_um - e.transverse_um;
    sa += da * da, st += dt * dt;
    ra += std::abs(da) / e.axial_um, rt += std::abs(dt) / e.transverse_um;
    within_a += std::abs(da) <= e.axial_err_um, within_t += std::abs(dt) <= e.transverse_err_um;
    char line[400];
    std::snprintf(line, sizeof line, "%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n",
                  e.force_pN, e.axial_um, e.axial_err_um, c.axial_model_um, da, e.transverse_um,
                  e.transverse_err_um, c.transverse_model_um, dt);
    ec << line;
    if (print)
      std::fprintf(stderr, "  %6.1f   %5.2f +- %4.2f / %5.2f      %5.2f +- %4.2f / %5.2f\n",
                   e.force_pN, e.axial_um, e.axial_err_um, c.axial_model_um, e.transverse_um,
                   e.transverse_err_um, c.transverse_model_um);
    points.push_back({{"force_pN", e.force_pN},
                      {"axial_model_um", c.axial_model_um},
                      {"axial_diff_um", da},
                      {"transverse_model_um", c.transverse_model_um},
                      {"transverse_diff_um", dt}});
  }
  const double n = std::max<double>(1, cmp.size());
  write_atomically(dir + "/experiment.csv", [&](std::ostream& os) { os << ec.str(); });
  const nlohmann::json j = {{"file", experiment_file},
                            {"compared_points", cmp.size()},
                            {"rms_axial_diff_um", std::sqrt(sa / n)},
                            {"rms_transverse_diff_um", std::sqrt(st / n)},
                            {"mean_axial_rel_error", ra / n},
                            {"mean_transverse_rel_error", rt / n},
                            {"axial_within_error_bars", within_a},
                            {"transverse_within_error_bars", within_t},
                            {"points", points}};
  if (print)
    std::fprintf(stderr,
                 "  mean relative error: axial %.1f%%, transverse %.1f%%; within the error bars: "
                 "axial %d of %zu, transverse %d of %zu\n",
                 100 * ra / n, 100 * rt / n, within_a, cmp.size(), within_t, cmp.size());
  return j;
}

std::vector<Segment> cross_section(const mesh::Surface& s, const Eigen::Vector3d& point,
                                   const Eigen::Vector3d& normal, const Eigen::Vector3d& u_axis) {
  const Eigen::Vector3d n = normal.normalized();
  const Eigen::Vector3d u = (u_axis - u_axis.dot(n) * n).normalized();
  const Eigen::Vector3d v = n.cross(u);
  std::vector<Segment> out;
  for (const auto& t : s.topology.triangles()) {
    double h[3];
    for (int k = 0; k < 3; ++k) h[k] = (s.x.col(t[k]) - point).dot(n);
    // A triangle crosses the plane where two of its edges change sign; a vertex exactly on
    // the plane counts as above it, so each crossing is found once.
    Eigen::Vector2d p[2];
    int m = 0;
    for (int k = 0; k < 3 && m < 2; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      const double ha = h[k], hb = h[(k + 1) % 3];
      if ((ha >= 0) == (hb >= 0)) continue;
      const Eigen::Vector3d q = s.x.col(a) + (ha / (ha - hb)) * (s.x.col(b) - s.x.col(a)) - point;
      p[m++] = {q.dot(u), q.dot(v)};
    }
    if (m == 2) out.push_back({p[0], p[1]});
  }
  return out;
}

void write_sections_csv(std::ostream& os, const std::string& prefix, const mesh::Surface& s) {
  const Eigen::Vector3d c = s.x.rowwise().mean();
  const Eigen::Vector3d ex = Eigen::Vector3d::UnitX(), ey = Eigen::Vector3d::UnitY(),
                        ez = Eigen::Vector3d::UnitZ();
  struct Plane {
    const char* name;
    Eigen::Vector3d normal, u;
  };
  // v = normal x u: the xy section is seen in (x, y), xz in (x, z), yz in (y, z).
  const Plane planes[] = {{"xy", ez, ex}, {"xz", -ey, ex}, {"yz", ex, ey}};
  char line[200];
  for (const Plane& p : planes)
    for (const Segment& g : cross_section(s, c, p.normal, p.u)) {
      std::snprintf(line, sizeof line, "%s,%s,%.6f,%.6f,%.6f,%.6f\n", prefix.c_str(), p.name,
                    g[0].x() * 1e-3, g[0].y() * 1e-3, g[1].x() * 1e-3, g[1].y() * 1e-3);
      os << line;
    }
}

}  // namespace erythro::studies
