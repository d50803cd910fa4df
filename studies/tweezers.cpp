#include "studies/tweezers.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "base/atomic_file.hpp"
#include "base/error.hpp"
#include "mesh/io.hpp"
#include "studies/checkpoint.hpp"
#include "studies/interrupt.hpp"
#include "studies/observables.hpp"

namespace erythro::studies {

Diameters tweezers_diameters(const mesh::Points& x, const std::vector<core::PointLoad>& loads) {
  double xmax = -1e300, xmin = 1e300;
  for (const auto& l : loads) {
    if (l.force.x() > 0) xmax = std::max(xmax, x(0, l.vertex));  // N+
    if (l.force.x() < 0) xmin = std::min(xmin, x(0, l.vertex));  // N-
  }
  const Eigen::Vector3d c = x.rowwise().mean();
  double r2 = 0;
  for (int v = 0; v < x.cols(); ++v)
    r2 =
        std::max(r2, (x(1, v) - c.y()) * (x(1, v) - c.y()) + (x(2, v) - c.z()) * (x(2, v) - c.z()));
  return {std::abs(xmax - xmin) * 1e-3, 2 * std::sqrt(r2) * 1e-3};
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

}  // namespace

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
  std::string rows;  // one per step done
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
    out.steps.push_back(j);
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
    const nlohmann::json c = {{"fingerprint", fingerprint},
                              {"steps_done", k + 1},
                              {"csv_rows", rows},
                              {"steps", out.steps},
                              {"x", flat_json(x)},
                              {"snapshots", snapshots},
                              {"preconditioner", preconditioner}};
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
