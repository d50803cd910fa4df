#include "studies/relax.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "base/error.hpp"
#include "mesh/self_intersection.hpp"
#include "minimizers/certify.hpp"
#include "minimizers/fire.hpp"
#include "minimizers/lbfgs.hpp"
#include "studies/observables.hpp"
#include "studies/report.hpp"

namespace erythro::studies {

SolverKind solver_from_string(const std::string& name) {
  if (name == "newton") return SolverKind::newton;
  if (name == "lbfgs") return SolverKind::lbfgs;
  if (name == "fire") return SolverKind::fire;
  if (name == "cgmd") return SolverKind::cgmd;
  throw Error("--solver: unknown solver '" + name + "' (newton, lbfgs, fire or cgmd)");
}

const char* to_string(SolverKind kind) {
  switch (kind) {
    case SolverKind::newton:
      return "newton";
    case SolverKind::lbfgs:
      return "lbfgs";
    case SolverKind::fire:
      return "fire";
    case SolverKind::cgmd:
      return "cgmd";
  }
  return "?";
}

const std::vector<std::string>& solver_names() {
  static const std::vector<std::string> names = {"newton", "lbfgs", "fire", "cgmd"};
  return names;
}

void Stopping::apply_to(RelaxSettings& s) const {
  s.tolerances.accuracy_rel = accuracy;
  s.tolerances.residual_rms_pN = residual_pN;
  s.tolerances.decrement_kBT = decrement_kBT;
  s.certify.verify = verify;
}

const std::vector<Setting<Stopping>>& stopping_settings() {
  using S = Stopping;
  ERYTHRO_SETTINGS_TABLE(
      static const std::vector<Setting<S>> table = {
          {.key = "accuracy",
           .flag = "--accuracy",
           .member = &S::accuracy,
           .unit = "",
           .help = "stop when every reported number's error estimate is at most this, relative to "
                   "its value (lengths that can close, like a centre thickness, are judged against "
                   "1% of the cell's diameter; the energy against the sum of its terms' sizes); 0: "
                   "off",
           .lo = 0,
           .hi = 1,
           .hi_open = true},
          {.key = "residual_pN",
           .flag = "--residual",
           .member = &S::residual_pN,
           .unit = "pN",
           .help = "stop when the RMS vertex force is at most this; given alone (no accuracy by "
                   "flag or scene), it replaces the accuracy rule (inf: off)",
           .lo = 0,
           .lo_open = true,
           .infinite_ok = true},
          {.key = "decrement_kBT",
           .flag = "--decrement",
           .member = &S::decrement_kBT,
           .unit = "kBT",
           .help = "... and the Newton decrement, the energy the quadratic model still expects to "
                   "gain, at most this (0: off)",
           .lo = 0},
          {.key = "verify",
           .flag = "--no-verify",
           .member = &S::verify,
           .unit = "",
           .help = "the second-order check (the flag: skip it; faster, and every output says "
                   "\"minimum\": \"unverified\")"},
      };)
  return table;
}

void Stopping::residual_alone(const Scene& scene, const std::string& table, bool accuracy_given,
                              bool residual_given) {
  auto in_scene = [&](const char* key) {
    return !table.empty() && scene.number(table + "." + key).has_value();
  };
  if ((residual_given || in_scene("residual_pN")) && !(accuracy_given || in_scene("accuracy")))
    accuracy = 0;
}

nlohmann::json Stopping::to_json() const {
  return {{"accuracy", accuracy},
          {"residual_pN", std::isfinite(residual_pN) ? nlohmann::json(residual_pN) : nullptr},
          {"decrement_kBT", decrement_kBT},
          {"verify", verify}};
}

namespace {
// Pure bending (both in-plane terms off) leaves nothing that holds the vertices apart along the
// surface: they slide, triangles degenerate, and the solver stops at the domain's boundary. Say
// so where it stops unconverged, and what to do: the paper keeps 1% of F_in-plane for its
// bending-only check (discussion of Fig. 5).
void explain_without_inplane_terms(const core::Energy& energy, minimizers::Report& r) {
  if (minimizers::converged(r) || energy.active(core::Term::wlc) ||
      energy.active(core::Term::plaquette))
    return;
  r.message +=
      ". With both in-plane terms off (scale_wlc = scale_plaquette = 0) nothing holds the "
      "junctions apart along the surface: they slide and plaquettes degenerate. Keep a small "
      "in-plane scale, as the paper's 1% (--scale-inplane 0.01)";
}
}  // namespace

minimizers::Report relax(const core::Energy& energy, mesh::Points& x, const RelaxSettings& s,
                         minimizers::Newton* newton) {
  const minimizers::EnergyProblem problem(energy);
  Eigen::VectorXd v = minimizers::flat(x);
  const char* name = to_string(s.solver);
  // Newton, FIRE and damped CGMD may be left by an exception (RelaxStopped); L-BFGS may not,
  // from inside NLopt's C code, so it does not poll s.stop.
  const bool poll_stop = s.stop && s.solver != SolverKind::lbfgs;
  minimizers::ProgressCallback progress;
  if (s.log || poll_stop)
    progress = [&s, name, poll_stop](const minimizers::Progress& p) {
      if (s.log) {
        char line[200];
        std::snprintf(line, sizeof line,
                      "%s %6d  E %.10e pN nm  residual %.3e pN RMS, %.3e max  step %.2g %s"
                      "  [%d factorizations, %d CG]  %.1f s\n",
                      name, p.iteration, p.energy, p.residual_rms_pN, p.residual_max_pN, p.step,
                      p.note, p.factorizations, p.pcg_iterations, p.wall_s);
        *s.log << line << std::flush;
      }
      // The solvers work on their own copy of the positions (v below), so leaving by an
      // exception leaves x unchanged.
      if (poll_stop && s.stop()) throw RelaxStopped();
    };
  minimizers::Newton local;
  minimizers::Newton& solver = newton ? *newton : local;
  minimizers::Minimizer m{name, {}, s.solver == SolverKind::newton, {}};
  switch (s.solver) {
    case SolverKind::newton:
      m.run = [&](const minimizers::Problem& p, Eigen::VectorXd& y,
                  const minimizers::Tolerances& t) {
        solver.options().tolerances = t;
        solver.options().globalization = s.globalization;
        solver.options().progress = progress;
        return solver.minimize(p, y);
      };
      m.factor_at = [&](const Eigen::VectorXd& y) -> minimizers::HessianFactor& {
        return solver.factor_at(y);
      };
      break;
    case SolverKind::fire:
      m.run = [&](const minimizers::Problem& p, Eigen::VectorXd& y,
                  const minimizers::Tolerances& t) {
        minimizers::FireOptions o;
        o.tolerances = t;
        o.progress = progress;
        o.progress_every = 1000;
        return minimizers::fire(p, y, o);
      };
      break;
    case SolverKind::cgmd:
      m.run = [&](const minimizers::Problem& p, Eigen::VectorXd& y,
                  const minimizers::Tolerances& t) {
        minimizers::DampedCgmdOptions o;
        o.tolerances = t;
        o.progress = progress;
        o.progress_every = 1000;
        return minimizers::damped_cgmd(p, y, o);
      };
      break;
    case SolverKind::lbfgs:
      m.run = [&](const minimizers::Problem& p, Eigen::VectorXd& y,
                  const minimizers::Tolerances& t) {
        minimizers::LbfgsOptions o;
        o.tolerances = t;
        o.memory = s.lbfgs_memory;
        o.progress = progress;
        o.progress_every = 500;
        return minimizers::lbfgs(p, y, o);
      };
      break;
  }
  const CellGoal shape(energy, CellGoal::Set::shape);
  minimizers::Tolerances tol = s.tolerances;
  tol.goal = s.goal ? s.goal : &shape;
  minimizers::CertifyOptions co = s.certify;
  if (s.log && !co.log)
    co.log = [&s, name](const std::string& what) { *s.log << name << ": " << what << "\n"; };
  minimizers::Report r = minimizers::minimize_certified(problem, v, m, tol, co);
  x = minimizers::points(v);
  explain_without_inplane_terms(energy, r);
  return r;
}

std::pair<int, int> farthest_pair(const mesh::Points& x) {
  const int n = static_cast<int>(x.cols());
  double best = -1;
  std::pair<int, int> pair{0, 0};
#pragma omp parallel
  {
    double b = -1;
    std::pair<int, int> p{0, 0};
#pragma omp for schedule(dynamic, 64) nowait
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j)
        if (const double d = (x.col(i) - x.col(j)).squaredNorm(); d > b) b = d, p = {i, j};
#pragma omp critical
    if (b > best || (b == best && p < pair)) best = b, pair = p;
  }
  return pair;
}

ShapeMetrics shape_metrics(const mesh::Topology& topology, const mesh::Points& x, bool diameter,
                           const Eigen::Vector3d* given_axis) {
  ShapeMetrics m;
  const int n = static_cast<int>(x.cols());
  if (n == 0) return m;
  const Eigen::Vector3d c = x.rowwise().mean();
  const Eigen::Matrix3Xd d = x.colwise() - c;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(d * d.transpose());
  // The smallest eigenvalue's: the shortest axis.
  const Eigen::Vector3d axis = given_axis ? *given_axis : Eigen::Vector3d(es.eigenvectors().col(0));
  m.axis = axis;
  if (diameter) {
    const auto [i, j] = farthest_pair(x);
    m.diameter_um = (x.col(i) - x.col(j)).norm() * 1e-3;
  }
  const Eigen::VectorXd h = axis.transpose() * d;  // height of each vertex along the axis
  m.thickness_um = (h.maxCoeff() - h.minCoeff()) * 1e-3;
  // Where the axis line c + t axis crosses the triangles (Moller-Trumbore, t per crossing).
  std::vector<double> t;
  for (const auto& tri : topology.triangles()) {
    const Eigen::Vector3d p0 = x.col(tri[0]), e1 = x.col(tri[1]) - p0, e2 = x.col(tri[2]) - p0;
    const Eigen::Vector3d q = axis.cross(e2);
    const double det = e1.dot(q);
    if (std::abs(det) < 1e-300) continue;
    const Eigen::Vector3d r = c - p0;
    const double u = r.dot(q) / det;
    const Eigen::Vector3d w = r.cross(e1);
    const double v = axis.dot(w) / det;
    if (u < 0 || v < 0 || u + v > 1) continue;
    t.push_back(e2.dot(w) / det);
  }
  m.center_crossings = static_cast<int>(t.size());
  if (t.size() < 2) return m;
  const auto [lo, hi] = std::minmax_element(t.begin(), t.end());
  m.center_thickness_um = (*hi - *lo) * 1e-3;
  // Dimple depths on the two sides: from the highest (lowest) vertex down (up) to the centre.
  const double top = h.maxCoeff() - *hi, bottom = *lo - h.minCoeff();
  m.dimple_depth_um = (top + bottom) * 1e-3;
  m.dimple_asymmetry = top + bottom > 0 ? std::abs(top - bottom) / (top + bottom) : 0.0;
  return m;
}

namespace {
// JSON has no NaN: an unknown number is null.
nlohmann::json nan_as_null(double v) {
  return std::isnan(v) ? nlohmann::json() : nlohmann::json(v);
}
}  // namespace

nlohmann::json report_json(const minimizers::Report& r) {
  return {{"solver", r.solver},
          {"stop_reason", minimizers::to_string(r.stop)},
          {"message", r.message},
          {"converged", minimizers::converged(r)},
          {"minimum", minimizers::to_string(r.minimum)},
          {"minimum_note", r.minimum_note},
          {"lowest_eigenvalue_pN_per_nm", nan_as_null(r.lowest_eigenvalue)},
          {"curvature_threshold_pN_per_nm", r.curvature_threshold},
          {"escapes", r.escapes},
          {"refinements", r.refinements},
          {"decrement_kBT", nan_as_null(r.decrement_kBT)},
          {"iterations", r.iterations},
          {"evaluations", r.evaluations},
          {"factorizations", r.factorizations},
          {"pcg_iterations", r.pcg_iterations},
          {"convex_steps", r.convex_steps},
          {"wall_s", r.wall_s},
          {"time_s",
           {{"assembly", r.time.assembly},
            {"factorization", r.time.factorization},
            {"solve", r.time.solve},
            {"line_search", r.time.line_search},
            {"certificate", r.time.certificate}}}};
}

nlohmann::json relax_summary(const core::Energy& energy, const mesh::Points& x,
                             const minimizers::Report& r) {
  nlohmann::json j = energy_report(energy, x);
  const nlohmann::json solver = report_json(r);
  for (auto& [k, v] : solver.items()) j[k] = v;
  j["residual_rms_pN"] = j["force_rms_pN"];
  j["residual_max_pN"] = j["force_max_pN"];
  const ShapeMetrics m = shape_metrics(energy.topology(), x);
  j["diameter_um"] = m.diameter_um;
  j["thickness_um"] = m.thickness_um;
  j["center_thickness_um"] = m.center_thickness_um;
  add_estimates(j, r.estimates);
  const std::string crossing = self_intersection(energy.topology(), x);
  j["self_intersecting"] = !crossing.empty();
  if (!crossing.empty()) j["self_intersection"] = crossing;
  return j;
}

std::string self_intersection(const mesh::Topology& topology, const mesh::Points& x) {
  try {
    mesh::check_self_intersections(x, topology.triangles(), "the shape");
    return "";
  } catch (const Error& e) {
    return e.what();
  }
}

}  // namespace erythro::studies
