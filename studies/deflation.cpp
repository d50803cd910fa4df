#include "studies/deflation.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <random>
#include <sstream>

#include "base/atomic_file.hpp"
#include "base/error.hpp"
#include "core/energy.hpp"
#include "core/moduli.hpp"
#include "core/units.hpp"
#include "mesh/generators.hpp"
#include "mesh/io.hpp"
#include "minimizers/stability.hpp"
#include "studies/continuation.hpp"
#include "studies/interrupt.hpp"
#include "studies/parameter_settings.hpp"
#include "studies/report.hpp"
#include "studies/tweezers.hpp"

namespace erythro::studies {

const char* classify_shape(const ShapeMetrics& m) {
  if (m.center_crossings < 2 || !(m.dimple_depth_um >= 0.1 * m.thickness_um)) return "other";
  return m.dimple_asymmetry < 0.5 ? "discocyte" : "stomatocyte";
}

namespace {

// Reduced volume v = Omega / (4 pi/3 R^3) with R = sqrt(A / 4 pi): 1 for a sphere.
double reduced_volume(double area, double volume) {
  const double R = std::sqrt(area / (4 * M_PI));
  return volume / (4.0 / 3.0 * M_PI * R * R * R);
}

__attribute__((format(printf, 2, 3))) void say(bool on, const char* fmt, ...) {
  if (!on) return;
  va_list args;
  va_start(args, fmt);
  std::vfprintf(stderr, fmt, args);
  va_end(args);
}

struct State {
  std::string branch;
  mesh::Points x;
  minimizers::Report report;
  ShapeMetrics metrics;
  std::string shape;
  core::EnergyTerms terms;
  double area = 0, volume = 0;
  bool stability_known = false;
  Eigen::VectorXd eigenvalues;
  double lowest_err = 0;          // the lowest eigenvalue's error estimate (relax_and_measure)
  Eigen::VectorXd lowest_mode;    // eigenvector of the lowest eigenvalue, if known
  std::string self_intersection;  // "" unless the shape passes through itself
  bool converged() const { return minimizers::converged(report); }
  // Unstable only when the lowest eigenvalue is below zero by more than its error.
  bool unstable() const {
    return stability_known && eigenvalues.size() &&
           eigenvalue_sign(eigenvalues[0], lowest_err) == "negative";
  }
  // A state that can be an answer: converged, not unstable, and a cell. A shape that passes
  // through itself can be a minimum of Eq. 1, which has no self-contact term, but is no cell.
  bool usable() const { return converged() && !unstable() && self_intersection.empty(); }
};

// The shape's side view: the section through the centroid containing the shortest principal
// axis (the disc's or cup's axis) and the longest.
void write_side_section(std::ostream& os, const std::string& prefix, const mesh::Surface& s) {
  const Eigen::Vector3d c = s.x.rowwise().mean();
  const Eigen::Matrix3Xd d = s.x.colwise() - c;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(d * d.transpose());
  // Eigenvalues ascending: column 1 is the middle axis (the section's normal), 2 the longest.
  const Eigen::Vector3d middle = es.eigenvectors().col(1), longest = es.eigenvectors().col(2);
  char line[200];
  // u along the longest axis, v = normal x u along the shortest: the height.
  for (const Segment& g : cross_section(s, c, middle, longest)) {
    std::snprintf(line, sizeof line, "%s,%.6f,%.6f,%.6f,%.6f\n", prefix.c_str(), g[0].x() * 1e-3,
                  g[0].y() * 1e-3, g[1].x() * 1e-3, g[1].y() * 1e-3);
    os << line;
  }
}

// The end state's relaxation and its lowest eigenpairs with an error estimate for the lowest
// eigenvalue: x is relaxed to 10 times the final residual and measured, then to the final
// residual and measured again. The eigenvalue moves by about |third derivative| dx between the
// two, dx ~ residual / lambda, so the difference bounds the error of the first and (Newton
// converging quadratically) overstates the second's; the Lanczos residual ||H v - lambda v||
// bounds the eigensolver's own error and is added.
struct Measured {
  minimizers::Report report;
  bool known = false;
  minimizers::Eigenpairs pairs;
  double lowest_err = 0;
  int iterations = 0;  // Newton iterations of both relaxations
  std::string failure;
};
Measured relax_and_measure(const core::Energy& energy, mesh::Points& x, RelaxSettings tight,
                           double final_residual, int count, bool relax_first, bool stability,
                           minimizers::Newton* newton) {
  Measured m;
  tight.tolerances.residual_rms_pN =
      std::min(tight.tolerances.residual_rms_pN, 10 * final_residual);
  if (relax_first) {
    m.report = relax(energy, x, tight, newton);
    m.iterations = m.report.iterations;
  }
  if (!stability) {
    tight.tolerances.residual_rms_pN = final_residual;
    m.report = relax(energy, x, tight, newton);
    m.iterations += m.report.iterations;
    return m;
  }
  const minimizers::EnergyProblem problem(energy);
  try {
    const minimizers::Eigenpairs loose =
        minimizers::lowest_eigenpairs(problem, minimizers::flat(x), count);
    tight.tolerances.residual_rms_pN = final_residual;
    m.report = relax(energy, x, tight, newton);
    m.iterations += m.report.iterations;
    m.pairs = minimizers::lowest_eigenpairs(problem, minimizers::flat(x), count);
    m.lowest_err = std::abs(m.pairs.values[0] - loose.values[0]) + m.pairs.residuals[0];
    m.known = true;
  } catch (const Error& err) {
    m.failure = err.what();
  }
  return m;
}

// The network's own shear modulus with the per-link reference: each reference triangle's
// plaquette and links are stress-free at their own size, and with p and Lmax/L0 fixed the
// closed-form mu of a uniform network goes exactly as 1/L0 (the WLC's V'(L0)/L0 and V''(L0),
// and the stress-free C_q / A0^(q+1), all scale so). Its area-weighted mean over the triangles
// (the Voigt average; for a spread of link lengths of a few percent it and the true effective
// modulus differ at second order) is mu_closed_form <L0 / L0_t>_A, L0_t the triangle's mean
// reference link length.
double network_mu_factor(const mesh::Topology& topo, const mesh::Points& reference, double L0) {
  double area = 0, sum = 0;
  for (int t = 0; t < topo.num_triangles(); ++t) {
    const auto& f = topo.triangles()[t];
    const Eigen::Vector3d a = reference.col(f[0]), b = reference.col(f[1]), c = reference.col(f[2]);
    const double A = 0.5 * (b - a).cross(c - a).norm();
    const double L = ((b - a).norm() + (c - b).norm() + (a - c).norm()) / 3;
    area += A;
    sum += A * L0 / L;
  }
  return sum / area;
}

}  // namespace

nlohmann::json run_deflation(const mesh::Surface& sphere, const core::Parameters& base,
                             const std::vector<DeflationCase>& cases, const DeflationSettings& ds,
                             const std::string& dir, const nlohmann::json& header) {
  const mesh::Topology& topo = sphere.topology;
  core::Parameters p0 = base;
  p0.reference = core::Reference::per_link;  // in-plane energy referenced to the sphere
  const double A0 = mesh::total_area(topo, sphere.x), V0 = mesh::enclosed_volume(topo, sphere.x);
  const double V_final = ds.final_volume_fraction * V0;
  // The other branch's start: the network mapped onto the biconcave Eq. 14 surface by equal
  // areas (its volume, 94.1 um^3, is 0.644 of the sphere's: the paper's 65%).
  const mesh::Points biconcave = mesh::map_equal_area(sphere, mesh::Eq14Surface::biconcave()).x;
  nlohmann::json out = header;
  out["sphere"] = {{"area_um2", A0 * 1e-6},
                   {"volume_um3", V0 * 1e-9},
                   {"final_volume_um3", V_final * 1e-9},
                   {"final_reduced_volume", reduced_volume(A0, V_final)}};
  out["classification"] =
      "dimple depth (thickness - centre thickness) >= 0.1 thickness, then discocyte if the "
      "dimple asymmetry |top - bottom| / (top + bottom) < 0.5, else stomatocyte; other: no "
      "dimple (docs/studies.md)";

  auto params_for = [&](const DeflationCase& c, double volume) {
    core::Parameters p = p0;
    p.k_bend_kBT = c.k_bend_kBT;
    p.scale_wlc = base.scale_wlc * c.inplane_scale;
    p.scale_plaquette = base.scale_plaquette * c.inplane_scale;
    p.area_desired_nm2 = A0;
    p.volume_desired_nm3 = volume;
    return p;
  };
  const bool progress = ds.progress;
  minimizers::Newton newton;  // one symbolic factorization for every relaxation

  // Relaxes x at the final volume and measures it (and its stability if asked).
  auto finish = [&](const DeflationCase& c, const std::string& branch, mesh::Points x,
                    bool relax_first) {
    const core::Parameters p = params_for(c, V_final);
    const core::Energy energy(topo, p, sphere.x);
    State s;
    s.branch = branch;
    const bool tighter = ds.final_residual_pN < ds.relax.tolerances.residual_rms_pN;
    Measured m = relax_and_measure(energy, x, ds.relax, ds.final_residual_pN, ds.eigenvalues,
                                   relax_first || tighter, ds.stability, &newton);
    s.report = m.report;
    s.x = std::move(x);
    s.terms = energy.evaluate(s.x);
    s.area = mesh::total_area(topo, s.x), s.volume = mesh::enclosed_volume(topo, s.x);
    s.metrics = shape_metrics(topo, s.x);
    s.shape = classify_shape(s.metrics);
    s.self_intersection = studies::self_intersection(topo, s.x);
    if (!s.self_intersection.empty())
      say(progress, "deflate: %s: the shape is not a cell: %s\n", branch.c_str(),
          s.self_intersection.c_str());
    if (!m.failure.empty())
      say(progress, "deflate: eigenvalues of %s failed: %s\n", branch.c_str(), m.failure.c_str());
    if (m.known) {
      s.stability_known = true;
      s.eigenvalues = m.pairs.values;
      s.lowest_err = m.lowest_err;
      s.lowest_mode = m.pairs.vectors.col(0);
    }
    char stability[128] = "";
    if (s.stability_known)
      std::snprintf(stability, sizeof stability, "  lowest eigenvalue %.3e +- %.1e pN/nm (%s)",
                    s.eigenvalues[0], s.lowest_err,
                    eigenvalue_sign(s.eigenvalues[0], s.lowest_err).c_str());
    say(progress,
        "deflate:   %-22s %-11s E %.8e pN nm  v %.4f  centre %.3f / %.3f um  asymmetry %.2f%s\n",
        branch.c_str(), s.shape.c_str(), s.terms.total(), reduced_volume(s.area, s.volume),
        s.metrics.center_thickness_um, s.metrics.thickness_um, s.metrics.dimple_asymmetry,
        stability);
    return s;
  };
  // An unstable state pushed along its lowest mode (largest vertex displacement
  // mode_perturbation_nm) and relaxed: where it goes is the branch it decays to.
  auto perturbed = [&](const DeflationCase& c, const State& s) {
    mesh::Points dx = minimizers::points(s.lowest_mode);
    const double m = dx.colwise().norm().maxCoeff();
    mesh::Points x = s.x + (ds.mode_perturbation_nm / m) * dx;
    return finish(c, s.branch + "+mode", std::move(x), true);
  };
  auto state_json = [&](const State& s) {
    nlohmann::json j = {{"branch", s.branch},
                        {"shape", s.shape},
                        {"energy_pN_nm", energy_json(s.terms)},
                        {"area_um2", s.area * 1e-6},
                        {"volume_um3", s.volume * 1e-9},
                        {"reduced_volume", reduced_volume(s.area, s.volume)},
                        {"max_diameter_um", s.metrics.diameter_um},
                        {"max_thickness_um", s.metrics.thickness_um},
                        {"center_thickness_um", s.metrics.center_thickness_um},
                        {"dimple_asymmetry", s.metrics.dimple_asymmetry},
                        {"converged", s.converged() || s.report.solver.empty()},
                        {"self_intersecting", !s.self_intersection.empty()}};
    if (!s.self_intersection.empty()) j["self_intersection"] = s.self_intersection;
    if (!s.report.solver.empty()) j["solver"] = report_json(s.report);
    if (s.stability_known) {
      j["lowest_eigenvalues_pN_per_nm"] =
          std::vector<double>(s.eigenvalues.data(), s.eigenvalues.data() + s.eigenvalues.size());
      j["lowest_eigenvalue_err_pN_per_nm"] = s.lowest_err;
      j["lowest_eigenvalue_sign"] = eigenvalue_sign(s.eigenvalues[0], s.lowest_err);
      j["stable"] = !s.unstable();
    }
    return j;
  };

  // Eq. 17's ratio lambda = kappa / (mu A) with the closed-form mu of the parameters (the
  // paper's way) or with the network's own (network_mu_factor).
  const double mu_network_factor = network_mu_factor(topo, sphere.x, p0.L0_nm);
  auto lambda_eq17 = [&](const core::Parameters& p, double inplane, double mu_factor = 1.0) {
    const core::Moduli m = core::homogenized_moduli(p);
    const double mu = m.mu_uN_per_m.closed_form * 1e-6 * inplane * mu_factor;  // N/m
    return m.kappa_J.closed_form / (mu * A0 * 1e-18);
  };

  auto case_name = [](const DeflationCase& c) {
    char name[64];
    std::snprintf(name, sizeof name, "kbend%g_inplane%g", c.k_bend_kBT, c.inplane_scale);
    return std::string(name);
  };
  // Every state found, per case; the JSON and the sections are rebuilt from them after each
  // case, so that an interrupted sweep keeps the cases done.
  std::vector<std::vector<State>> found(cases.size());
  auto emit = [&] {
    out["cases"] = nlohmann::json::array();
    std::ostringstream sections;
    sections << "case,branch,u0_um,v0_um,u1_um,v1_um\n";
    for (size_t i = 0; i < cases.size(); ++i) {
      if (found[i].empty()) continue;
      const DeflationCase& c = cases[i];
      const std::vector<State>& states = found[i];
      const std::string name = case_name(c);
      // The ground state: the lowest energy among the converged states that are minima.
      const State* ground = nullptr;
      for (const State& s : states)
        if (s.usable() && (!ground || s.terms.total() < ground->terms.total())) ground = &s;
      nlohmann::json cj = {
          {"name", name},
          {"k_bend_kBT", c.k_bend_kBT},
          {"inplane_scale", c.inplane_scale},
          {"lambda_eq17", lambda_eq17(params_for(c, V_final), c.inplane_scale)},
          {"lambda_eq17_network",
           lambda_eq17(params_for(c, V_final), c.inplane_scale, mu_network_factor)}};
      if (ground) {
        const nlohmann::json g = state_json(*ground);
        for (const char* k : {"shape", "energy_pN_nm", "reduced_volume", "max_diameter_um",
                              "max_thickness_um", "center_thickness_um", "branch"})
          cj[k] = g[k];
      } else {
        cj["shape"] = "other";
        cj["note"] = "no converged stable end state";
      }
      // Both branches, where both exist: the lowest energy of each shape class.
      nlohmann::json by_shape = nlohmann::json::object();
      for (const State& s : states)
        if (s.usable() && (!by_shape.contains(s.shape) ||
                           s.terms.total() < by_shape[s.shape]["energy_pN_nm"].get<double>()))
          by_shape[s.shape] = {{"energy_pN_nm", s.terms.total()}, {"branch", s.branch}};
      cj["lowest_energy_by_shape"] = by_shape;
      if (by_shape.contains("discocyte") && by_shape.contains("stomatocyte"))
        cj["discocyte_minus_stomatocyte_pN_nm"] =
            by_shape["discocyte"]["energy_pN_nm"].get<double>() -
            by_shape["stomatocyte"]["energy_pN_nm"].get<double>();
      nlohmann::json branches = nlohmann::json::array();
      for (const State& s : states) {
        branches.push_back(state_json(s));
        write_side_section(sections, name + "," + s.branch, {topo, s.x});
      }
      cj["branches"] = branches;
      out["cases"].push_back(cj);
    }
    const std::string text = out.dump(2);
    write_atomically(dir + "/deflation.json", [&](std::ostream& os) { os << text << '\n'; });
    write_atomically(dir + "/sections.csv", [&](std::ostream& os) { os << sections.str(); });
  };
  auto keep = [&](size_t i, State s) {
    const std::string stem = dir + "/" + case_name(cases[i]) + "_" + s.branch;
    mesh::write_vtp(stem + ".vtp", {topo, s.x}, {});
    mesh::write_ply(stem + ".ply", {topo, s.x});  // for the renders of scripts/plot.py
    found[i].push_back(std::move(s));
  };

  // Pass 1, per case: Eq. 16's deflation from the sphere, the biconcave start, and unstable
  // states pushed along their unstable mode.
  for (size_t i = 0; i < cases.size(); ++i) {
    const DeflationCase& c = cases[i];
    say(progress, "deflate: case %s\n", case_name(c).c_str());
    {
      mesh::Points x = sphere.x;
      std::mt19937_64 rng(ds.seed);
      std::normal_distribution<double> normal(0.0, ds.start_perturbation_nm);
      for (int k = 0; k < x.size(); ++k) x.data()[k] += normal(rng);
      minimizers::Report last;
      for (int k = 1; k <= ds.steps; ++k) {
        const double V = V0 + (V_final - V0) * k / ds.steps;  // Eq. 16
        const core::Energy energy(topo, params_for(c, V), sphere.x);
        last = relax(energy, x, ds.relax, &newton);
        say(progress, "deflate:   step %2d/%d  Omega %.2f um^3 (v %.3f)  %s in %d steps, %.1f s\n",
            k, ds.steps, V * 1e-9, reduced_volume(A0, V), minimizers::to_string(last.stop),
            last.iterations, last.wall_s);
      }
      State s = finish(c, "deflation", x, false);
      if (s.report.solver.empty()) s.report = last;
      keep(i, std::move(s));
    }
    keep(i, finish(c, "biconcave_start", biconcave, true));
    for (size_t k = 0, n = found[i].size(); k < n; ++k)
      if (found[i][k].unstable()) keep(i, perturbed(c, found[i][k]));
    emit();
  }
  // Pass 2, the other branch where a case found only one: started from the nearest case's
  // stable state of the missing class (same in-plane scale), so that both branches' energies
  // can be compared where both are local minima.
  auto has = [&](size_t i, const std::string& shape) {
    for (const State& s : found[i])
      if (s.shape == shape && s.usable()) return true;
    return false;
  };
  for (size_t i = 0; i < cases.size(); ++i)
    for (const std::string shape : {"discocyte", "stomatocyte"}) {
      if (has(i, shape)) continue;
      const State* seed = nullptr;
      size_t from = 0;
      double best = 1e300;
      for (size_t j = 0; j < cases.size(); ++j) {
        if (j == i || cases[j].inplane_scale != cases[i].inplane_scale) continue;
        const double dist = std::abs(std::log(cases[j].k_bend_kBT / cases[i].k_bend_kBT));
        for (const State& s : found[j])
          if (s.shape == shape && s.usable() && dist < best) seed = &s, from = j, best = dist;
      }
      if (!seed) continue;
      say(progress, "deflate: case %s: the %s branch, from %s\n", case_name(cases[i]).c_str(),
          shape.c_str(), case_name(cases[from]).c_str());
      State s = finish(cases[i], "from_" + case_name(cases[from]), seed->x, true);
      keep(i, std::move(s));
      emit();
    }
  for (size_t i = 0; i < cases.size(); ++i)
    say(progress, "deflate: %s: ground state %s\n", case_name(cases[i]).c_str(),
        out["cases"][i]["shape"].get<std::string>().c_str());

  // One continuation point: the state at k_bend k (full in-plane energy, the final volume)
  // relaxed from `start`, with its lowest eigenvalue and that eigenvalue's error.
  const BranchSolver solve_point = [&](double k, const mesh::Points& start) {
    const core::Energy energy(topo, params_for({k, 1.0}, V_final), sphere.x);
    mesh::Points x = start;
    const Measured m =
        relax_and_measure(energy, x, ds.relax, ds.final_residual_pN, 2, true, true, &newton);
    BranchPoint b;
    b.k = k;
    b.minimum =
        minimizers::converged(m.report) && m.known && studies::self_intersection(topo, x).empty();
    const ShapeMetrics sm = shape_metrics(topo, x);
    b.shape = classify_shape(sm);
    b.energy = energy.evaluate(x).total();
    // The energy's error estimate: the Newton decrement g^T H^-1 g / 2 (studies/observables.hpp).
    b.energy_err =
        std::isfinite(m.report.decrement_kBT) ? m.report.decrement_kBT * core::units::kBT : 0;
    b.iterations = m.iterations;
    if (m.known) {
      b.lambda1 = m.pairs.values[0], b.lambda1_err = m.lowest_err;
      b.mode = m.pairs.vectors.col(0);
    }
    b.detail = {{"reduced_volume",
                 reduced_volume(mesh::total_area(topo, x), mesh::enclosed_volume(topo, x))},
                {"max_diameter_um", sm.diameter_um},
                {"center_thickness_um", sm.center_thickness_um},
                {"dimple_asymmetry", sm.dimple_asymmetry}};
    b.x = std::move(x);
    return b;
  };
  // kappa and lambda (both mu's) at a threshold, with lambda's error (kappa goes as k_bend).
  auto with_ratio = [&](const Threshold& t) {
    nlohmann::json j = to_json(t);
    if (!std::isfinite(t.k)) return j;
    const core::Parameters p = params_for({t.k, 1.0}, V_final);
    j["kappa_J"] = core::homogenized_moduli(p).kappa_J.closed_form;
    j["lambda"] = lambda_eq17(p, 1.0, mu_network_factor);
    j["lambda_error"] = j["lambda"].get<double>() * t.error / t.k;
    j["lambda_closed_form_mu"] = lambda_eq17(p, 1.0);
    return j;
  };
  auto continue_branches = [&]() {
    nlohmann::json j;
    std::vector<size_t> full;  // the full in-plane cases, by k_bend
    for (size_t i = 0; i < cases.size(); ++i)
      if (cases[i].inplane_scale == 1) full.push_back(i);
    std::sort(full.begin(), full.end(),
              [&](size_t a, size_t b) { return cases[a].k_bend_kBT < cases[b].k_bend_kBT; });
    if (full.size() < 2) {
      j["note"] = "the continuation needs two cases at full in-plane energy (its range)";
      return j;
    }
    const double k_soft = cases[full.front()].k_bend_kBT, k_stiff = cases[full.back()].k_bend_kBT;
    // A branch starts at the usable state of its class nearest the end it starts from.
    auto start_of = [&](const std::string& shape, bool from_stiff) -> std::optional<BranchPoint> {
      for (size_t n = 0; n < full.size(); ++n) {
        const size_t i = from_stiff ? full[full.size() - 1 - n] : full[n];
        for (const State& st : found[i])
          if (st.shape == shape && st.usable()) {
            BranchPoint b = solve_point(cases[i].k_bend_kBT, st.x);
            if (b.minimum && b.shape == shape) return b;
          }
      }
      return std::nullopt;
    };
    ContinuationSettings cs;
    cs.step = ds.continuation_step;
    cs.max_points = ds.continuation_points;
    cs.progress = progress;
    std::optional<Branch> disc, cup;
    if (auto b = start_of("discocyte", true)) {
      cs.k_end = k_soft;
      disc = continue_branch(solve_point, std::move(*b), cs);
    }
    if (auto b = start_of("stomatocyte", false)) {
      cs.k_end = k_stiff;
      cup = continue_branch(solve_point, std::move(*b), cs);
    }
    j["branches"] = nlohmann::json::object();
    if (disc) {
      j["branches"]["discocyte"] = to_json(*disc);
      j["stability_loss"] = with_ratio(stability_loss(*disc));
      j["shape_transition"] =
          with_ratio(shape_transition(*disc, solve_point, "discocyte", "stomatocyte"));
    } else {
      j["stability_loss"] = {{"found", false}, {"note", "no stable discocyte to start from"}};
    }
    if (cup) {
      j["branches"]["stomatocyte"] = to_json(*cup);
      j["stomatocyte_stability_loss"] = with_ratio(stability_loss(*cup));
    }
    if (disc && cup)
      j["energy_crossing"] =
          with_ratio(energy_crossing(*disc, *cup, solve_point, solve_point, progress));
    else
      j["energy_crossing"] = {{"found", false}, {"note", "one of the branches was not found"}};
    return j;
  };

  // Eq. 17 by continuation (studies/continuation.hpp): the discocyte branch followed down in
  // k_bend from the stiffest case's disc, the stomatocyte branch up from the softest case's cup
  // (full in-plane energy, the final volume), each point a verified minimum with its lowest
  // eigenvalue; where each loses stability, and where their energies cross.
  nlohmann::json critical = {
      {"method",
       "continuation of the discocyte and stomatocyte branches in k_bend (secant predictor in "
       "ln k_bend, each point a verified minimum at the final volume); the stability loss from "
       "the lowest non-rigid eigenvalue along each branch, the energy crossing from both"},
      {"mu_closed_form_uN_per_m", core::homogenized_moduli(p0).mu_uN_per_m.closed_form},
      {"mu_network_uN_per_m",
       core::homogenized_moduli(p0).mu_uN_per_m.closed_form * mu_network_factor}};
  if (ds.stability && ds.continuation_points > 1)
    critical.update(continue_branches());
  else
    critical["note"] = "no continuation (stability or continuation_points off)";
  for (const char* key :
       {"stability_loss", "shape_transition", "stomatocyte_stability_loss", "energy_crossing"})
    if (critical.contains(key) && critical[key].value("found", false))
      say(progress, "deflate: Eq. 17 %s: k_bend %.5g +- %.2g kBT (lambda = %.3g)\n", key,
          critical[key]["k_bend_kBT"].get<double>(), critical[key]["error_kBT"].get<double>(),
          critical[key]["lambda"].get<double>());
  out["critical_eq17"] = critical;
  const std::string text = out.dump(2);
  write_atomically(dir + "/deflation.json", [&](std::ostream& os) { os << text << '\n'; });
  return out;
}

const std::vector<Setting<DeflateSettings>>& deflate_settings() {
  using S = DeflateSettings;
  ERYTHRO_SETTINGS_TABLE(
      static const std::vector<Setting<S>> table = {
          {.key = "k_bend_kBT",
           .flag = "--k-bend-values",
           .member = &S::k_bend_kBT,
           .unit = "kBT",
           .help = "bending constants to sweep at full in-plane energy",
           .lo = 0,
           .lo_open = true},
          {.key = "inplane_scaled_k_bend_kBT",
           .flag = "--inplane-scaled-k-bend-values",
           .member = &S::inplane_scaled_k_bend_kBT,
           .unit = "kBT",
           .help = "bending constants to sweep at inplane_scale",
           .lo = 0,
           .lo_open = true},
          {.key = "inplane_scale",
           .flag = "--inplane-scale",
           .member = &S::inplane_scale,
           .unit = "",
           .help = "scale of both in-plane terms in the scaled cases (the paper's 1%)",
           .lo = 0},
          {.key = "area_um2",
           .flag = "--area-um2",
           .member = &S::area_um2,
           .unit = "um^2",
           .help = "area the sphere network is scaled to (the paper's: pi D0^2)",
           .lo = 0,
           .lo_open = true},
          {.key = "final_volume_fraction",
           .flag = "--final-volume-fraction",
           .member = &S::final_volume_fraction,
           .unit = "",
           .help = "volume at the end over the sphere's (Eq. 16)",
           .lo = 0,
           .lo_open = true,
           .hi = 1},
          {.key = "steps",
           .flag = "--steps",
           .member = &S::steps,
           .unit = "",
           .help = "deflation steps (Eq. 16)",
           .lo = 1,
           .hi = 10000},
          {.key = "start_perturbation_nm",
           .flag = "--start-perturbation",
           .member = &S::start_perturbation_nm,
           .unit = "nm",
           .help = "seeded random displacement of the sphere (breaks its symmetry)",
           .lo = 0},
          {.key = "mode_perturbation_nm",
           .flag = "--mode-perturbation",
           .member = &S::mode_perturbation_nm,
           .unit = "nm",
           .help = "largest displacement along an unstable mode",
           .lo = 0},
          {.key = "eigenvalues",
           .flag = "--eigenvalues",
           .member = &S::eigenvalues,
           .unit = "",
           .help = "lowest non-rigid Hessian eigenvalues of each end state",
           .lo = 1,
           .hi = 100},
          {.key = "stability",
           .flag = "--no-stability",
           .member = &S::stability,
           .unit = "",
           .help = "compute the eigenvalues and Eq. 17 (the flag: skip them)"},
          {.key = "continuation_points",
           .flag = "--continuation-points",
           .member = &S::continuation_points,
           .unit = "",
           .help = "Eq. 17: most points of each branch's continuation in k_bend (0: none)",
           .lo = 0,
           .hi = 1000},
          {.key = "continuation_step",
           .flag = "--continuation-step",
           .member = &S::continuation_step,
           .unit = "",
           .help = "Eq. 17: the continuation's first step, in ln k_bend",
           .lo = 0,
           .lo_open = true,
           .hi = 1},
          {.key = "solver",
           .flag = "--solver",
           .member = &S::solver,
           .unit = "",
           .help = "the minimizer of each step",
           .choices = solver_names()},
          {.key = "final_residual_pN",
           .flag = "--final-residual",
           .member = &S::final_residual_pN,
           .unit = "pN",
           .help = "RMS residual end states are relaxed to before they are measured",
           .lo = 0,
           .lo_open = true},
          {.key = "plot",
           .flag = "--no-plot",
           .member = &S::plot,
           .unit = "",
           .help = "draw the PNG figure (the flag: no figure)",
           .fingerprint = false},
      };)
  return table;
}

std::vector<DeflationCase> DeflateStudy::cases() const {
  std::vector<DeflationCase> cases;
  for (double k : settings.k_bend_kBT) cases.push_back({k, 1.0});
  for (double k : settings.inplane_scaled_k_bend_kBT) cases.push_back({k, settings.inplane_scale});
  return cases;
}

nlohmann::json DeflateStudy::to_json() const {
  nlohmann::json jc = nlohmann::json::array();
  for (const DeflationCase& c : cases())
    jc.push_back({{"k_bend_kBT", c.k_bend_kBT}, {"inplane_scale", c.inplane_scale}});
  nlohmann::json j = {{"study", "deflate"},
                      {"network", network.describe()},
                      {"parameters", studies::to_json(parameters)},
                      {"cases", jc},
                      {"stopping", stopping.to_json()}};
  j.update(settings_json(deflate_settings(), settings));
  return network.with_units(j);
}

nlohmann::json run_deflate(const DeflateStudy& study, const std::string& dir, bool quiet,
                           const GivenStart* given, mesh::Surface* sphere_out) {
  const DeflateSettings& s = study.settings;
  check_settings(deflate_settings(), s, "deflate.");
  if (study.network.shape != "sphere")
    throw Error("network.shape: deflation starts from the sphere, not the " + study.network.shape);
  DeflationSettings ds;
  ds.final_volume_fraction = s.final_volume_fraction;
  ds.steps = s.steps;
  ds.start_perturbation_nm = s.start_perturbation_nm;
  ds.mode_perturbation_nm = s.mode_perturbation_nm;
  ds.eigenvalues = s.eigenvalues;
  ds.stability = s.stability;
  ds.continuation_points = s.continuation_points;
  ds.continuation_step = s.continuation_step;
  ds.final_residual_pN = s.final_residual_pN;
  ds.seed = study.network.seed;
  ds.relax.solver = solver_from_string(s.solver);
  study.stopping.apply_to(ds.relax);
  ds.relax.stop = interrupted;
  ds.progress = !quiet;

  const std::string name = given ? given->name : study.network.describe();
  say(!quiet, "deflate: %s\n", name.c_str());
  core::Parameters params = study.parameters;
  StartNetwork start = given ? given->network : make_network(study.network, params.L0_nm);
  {
    // The file as read (before the scaling below), with the reference deflation uses.
    core::Parameters p = params;
    p.reference = core::Reference::per_link;
    check_input_scale(study.network, start, p, given);
  }
  mesh::Surface sphere = std::move(start.surface);
  sphere.x *= std::sqrt(s.area_um2 * 1e6 / mesh::total_area(sphere.topology, sphere.x));
  if (start.coarse_grain) params = params.coarse_grained(mean_link_length(sphere));
  std::filesystem::create_directories(dir);
  nlohmann::json header = {{"network", name},
                           {"vertices", sphere.topology.num_vertices()},
                           {"coarse_grained", start.coarse_grain},
                           {"parameters", studies::to_json(params)},
                           {"steps", ds.steps},
                           {"stopping", study.stopping.to_json()},
                           {"final_volume_fraction", ds.final_volume_fraction}};
  header.update(study.network.units_json());
  if (!study.scene.empty()) header["scene"] = study.scene;
  if (sphere_out) *sphere_out = sphere;
  return run_deflation(sphere, params, study.cases(), ds, dir, header);
}

}  // namespace erythro::studies
