#include "studies/md_check.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "base/atomic_file.hpp"
#include "base/error.hpp"
#include "core/energy.hpp"
#include "core/units.hpp"
#include "minimizers/fire.hpp"
#include "studies/md.hpp"
#include "studies/parameter_settings.hpp"
#include "studies/relax.hpp"
#include "studies/tweezers.hpp"

namespace erythro::studies {

namespace {

using Clock = std::chrono::steady_clock;

// One point on the way of an MD-style minimizer to the minimum.
struct Approach {
  int64_t step;
  double wall_s, energy, residual_rms_pN;
  Diameters d;
};

// The wall time from which the diameters stay within `accuracy` (relative) of the reference's:
// the first sample after the last one outside; -1 if the last sample is outside.
double time_to_accuracy(const std::vector<Approach>& a, const Diameters& ref, double accuracy) {
  auto inside = [&](const Diameters& d) {
    return std::abs(d.axial_um - ref.axial_um) <= accuracy * ref.axial_um &&
           std::abs(d.transverse_um - ref.transverse_um) <= accuracy * ref.transverse_um;
  };
  for (size_t i = a.size(); i-- > 0;)
    if (!inside(a[i].d)) return i + 1 < a.size() ? a[i + 1].wall_s : -1.0;
  return a.empty() ? -1.0 : a.front().wall_s;
}

nlohmann::json approach_json(const std::vector<Approach>& a, const Diameters& ref,
                             double newton_energy, double accuracy) {
  const Approach& last = a.back();
  return {{"steps", last.step},
          {"wall_s", last.wall_s},
          {"energy_pN_nm", last.energy},
          {"energy_diff_pN_nm", last.energy - newton_energy},
          {"energy_diff_kBT", (last.energy - newton_energy) / core::units::kBT},
          {"residual_rms_pN", last.residual_rms_pN},
          {"axial_um", last.d.axial_um},
          {"transverse_um", last.d.transverse_um},
          {"time_to_accuracy_s", time_to_accuracy(a, ref, accuracy)}};
}

}  // namespace

nlohmann::json md_check(const mesh::Surface& start, const mesh::Points& reference,
                        const core::Parameters& params, const MdCheckSettings& settings,
                        const std::string& dir, bool progress) {
  const MdCheckSettings s = settings.resolved();
  const minimizers::CgmdSettings cgmd = s.cgmd();
  std::filesystem::create_directories(dir);
  const std::vector<core::PointLoad> unit = core::tweezers_loads(start.x, 1.0);
  // The common start: the network relaxed at F = 0.
  mesh::Points x0 = start.x;
  RelaxSettings rs;
  rs.tolerances.residual_rms_pN = s.newton_residual_pN;
  minimizers::Newton newton;
  {
    const core::Energy e(start.topology, params, reference);
    const minimizers::Report r = relax(e, x0, rs, &newton);
    if (!minimizers::converged(r))
      throw Error("md-check: the relaxation at F = 0 did not converge: " + r.message);
    if (progress)
      std::fprintf(stderr, "md-check: relaxed at F = 0 in %d Newton steps, %.1f s\n", r.iterations,
                   r.wall_s);
  }
  nlohmann::json forces = nlohmann::json::array();
  std::ostringstream csv;
  csv << "force_pN,method,axial_um,axial_err_um,transverse_um,transverse_err_um,energy_pN_nm,"
         "steps,wall_s,time_to_accuracy_s\n";
  char line[512];
  for (double F : s.forces_pN) {
    std::vector<core::PointLoad> loads = F > 0 ? unit : std::vector<core::PointLoad>{};
    for (auto& l : loads) l.force *= F;
    const core::Energy energy(start.topology, params, reference, loads);
    const minimizers::EnergyProblem problem(energy);
    char name[64];
    std::snprintf(name, sizeof name, "F%gpN", F);
    const std::string fdir = dir + "/" + name;
    std::filesystem::create_directories(fdir);

    // Newton, straight from the F = 0 shape (one load step).
    mesh::Points xn = x0;
    const minimizers::Report rn = relax(energy, xn, rs, &newton);
    const Diameters dn = tweezers_diameters(xn, unit);
    if (progress)
      std::fprintf(stderr,
                   "md-check: F = %g pN: Newton %s in %d steps, %.2f s: axial %.4f um, "
                   "transverse %.4f um\n",
                   F, minimizers::to_string(rn.stop), rn.iterations, rn.wall_s, dn.axial_um,
                   dn.transverse_um);
    nlohmann::json j = {{"force_pN", F},
                        {"newton",
                         {{"axial_um", dn.axial_um},
                          {"transverse_um", dn.transverse_um},
                          {"energy_pN_nm", rn.energy},
                          {"iterations", rn.iterations},
                          {"wall_s", rn.wall_s},
                          {"converged", minimizers::converged(rn)}}}};
    std::snprintf(line, sizeof line, "%g,newton,%.10g,0,%.10g,0,%.12g,%d,%.6g,%.6g\n", F,
                  dn.axial_um, dn.transverse_um, rn.energy, rn.iterations, rn.wall_s, rn.wall_s);
    csv << line;

    // The damped CGMD run (T0 = 0) and FIRE from the F = 0 shape.
    std::ostringstream dcsv;
    dcsv << "method,step,wall_s,energy_pN_nm,residual_rms_pN,axial_um,transverse_um\n";
    auto record = [&](const char* method, std::vector<Approach>& a, int64_t step,
                      const Eigen::VectorXd& x, double wall) {
      Eigen::VectorXd g;
      const double e = problem.value(x, &g);
      const Diameters d = tweezers_diameters(minimizers::points(x), unit);
      a.push_back({step, wall, e, minimizers::residual(g).rms, d});
      char l[256];
      std::snprintf(l, sizeof l, "%s,%lld,%.6g,%.12g,%.6g,%.10g,%.10g\n", method,
                    static_cast<long long>(step), wall, e, a.back().residual_rms_pN, d.axial_um,
                    d.transverse_um);
      dcsv << l;
    };
    std::vector<Approach> damped, fire_run;
    {
      minimizers::CgmdSettings c = cgmd;
      c.temperature_K = 0;
      c.initial_temperature_K = 0;
      const auto t0 = Clock::now();
      auto wall = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
      minimizers::Cgmd md(problem, minimizers::flat(x0), c);
      double next_progress = 30;
      record("damped", damped, 0, md.positions(), 0.0);
      while (md.steps() < s.damped_max_steps &&
             damped.back().residual_rms_pN > s.damped_residual_pN) {
        for (int i = 0; i < s.sample_every; ++i)
          if (!md.step())
            throw Error("md-check: F = " + std::to_string(F) + " pN, damped run: " + md.failure());
        const double w = wall();
        record("damped", damped, md.steps(), md.positions(), w);
        if (progress && w > next_progress) {
          next_progress = w + 30;
          std::fprintf(stderr,
                       "md-check: F = %g pN: damped step %lld, residual %.3g pN RMS, axial %.4f "
                       "um, transverse %.4f um, %.0f s\n",
                       F, static_cast<long long>(md.steps()), damped.back().residual_rms_pN,
                       damped.back().d.axial_um, damped.back().d.transverse_um, w);
        }
      }
    }
    {
      minimizers::FireOptions fo;
      fo.mass_Da = s.mass_Da;
      fo.omega_dt = s.omega_dt;
      fo.dt_ns = s.dt_ns;
      fo.tolerances.residual_rms_pN = s.damped_residual_pN;
      fo.tolerances.max_iterations = static_cast<int>(s.damped_max_steps);
      const auto t0 = Clock::now();
      double paused = 0;
      fo.observe_every = s.sample_every;
      fo.observe = [&](int step, const Eigen::VectorXd& x) {
        const auto t = Clock::now();
        record("fire", fire_run, step, x, std::chrono::duration<double>(t - t0).count() - paused);
        paused += std::chrono::duration<double>(Clock::now() - t).count();
      };
      if (progress) {
        fo.progress_every = 10000;
        fo.progress = [F](const minimizers::Progress& p) {
          std::fprintf(stderr, "md-check: F = %g pN: FIRE step %d, residual %.3g pN RMS, %.0f s\n",
                       F, p.iteration, p.residual_rms_pN, p.wall_s);
        };
      }
      Eigen::VectorXd x = minimizers::flat(x0);
      const minimizers::Report r = minimizers::fire(problem, x, fo);
      record("fire", fire_run, r.iterations, x, r.wall_s - paused);
    }
    write_atomically(fdir + "/damped.csv", [&](std::ostream& os) { os << dcsv.str(); });
    for (auto [method, a] : {std::pair{"damped", &damped}, std::pair{"fire", &fire_run}}) {
      j[method] = approach_json(*a, dn, rn.energy, s.accuracy);
      const Approach& last = a->back();
      std::snprintf(line, sizeof line, "%g,%s,%.10g,0,%.10g,0,%.12g,%lld,%.6g,%.6g\n", F, method,
                    last.d.axial_um, last.d.transverse_um, last.energy,
                    static_cast<long long>(last.step), last.wall_s,
                    j[method]["time_to_accuracy_s"].get<double>());
      csv << line;
      if (progress)
        std::fprintf(stderr,
                     "md-check: F = %g pN: %s %lld steps, %.2f s: energy %+.2e kBT from "
                     "Newton's, axial %.4f um, transverse %.4f um, within %.0e of Newton after "
                     "%.2f s\n",
                     F, method, static_cast<long long>(last.step), last.wall_s,
                     j[method]["energy_diff_kBT"].get<double>(), last.d.axial_um,
                     last.d.transverse_um, s.accuracy,
                     j[method]["time_to_accuracy_s"].get<double>());
    }

    // Thermal CGMD at T0 from the F = 0 shape: averages after equilibration.
    MdRunSettings run;
    run.cgmd = cgmd;
    run.steps = s.thermal_steps;
    run.sample_every = s.sample_every;
    run.checkpoint_every = std::max<int64_t>(s.thermal_steps / 10, 1);
    run.equilibration_steps = s.equilibration_steps;
    run.progress = progress;
    run.progress_every_s = 30;
    run.diameter_loads = unit;  // at F = 0 too
    const nlohmann::json fingerprint = {{"study", "md-check"}, {"force_pN", F}};
    const MdResult m = run_md(energy, {start.topology, s.thermal_start == "loaded" ? xn : x0}, run,
                              fdir, false, fingerprint);
    if (!m.failure.empty())
      throw Error("md-check: F = " + std::to_string(F) + " pN, thermal run: " + m.failure);
    if (m.interrupted) throw Error("md-check: interrupted");
    const auto& avg = m.summary["averages"];
    nlohmann::json th = {{"steps", m.summary["steps"]},
                         {"wall_s", m.summary["wall_s"]},
                         {"temperature_K", avg["temperature_K"]},
                         {"energy_pN_nm", avg["energy_pN_nm"]}};
    for (const char* key : {"axial_um", "transverse_um"}) {
      nlohmann::json a = avg[key];
      const double ref = key == std::string("axial_um") ? dn.axial_um : dn.transverse_um;
      a["diff_from_newton"] = a["mean"].get<double>() - ref;
      a["rel_diff_from_newton"] = (a["mean"].get<double>() - ref) / ref;
      th[key] = a;
    }
    // Equipartition: for a harmonic well, <U> - U_min = (n_dof / 2) kB T.
    th["potential_excess_per_half_kBT_dof"] =
        (avg["energy_pN_nm"]["mean"].get<double>() - rn.energy) /
        (0.5 * m.summary["degrees_of_freedom"].get<int>() * minimizers::kBoltzmannPnNmPerK *
         s.temperature_K);
    if (avg.contains("mean_shape")) {
      nlohmann::json ms = avg["mean_shape"];
      ms["axial_rel_diff_from_newton"] = (ms["axial_um"].get<double>() - dn.axial_um) / dn.axial_um;
      ms["transverse_rel_diff_from_newton"] =
          (ms["transverse_um"].get<double>() - dn.transverse_um) / dn.transverse_um;
      th["mean_shape"] = ms;
    }
    j["md"] = th;
    std::snprintf(line, sizeof line, "%g,cgmd_300K,%.10g,%.6g,%.10g,%.6g,%.12g,%lld,%.6g,\n", F,
                  th["axial_um"]["mean"].get<double>(), th["axial_um"]["error"].get<double>(),
                  th["transverse_um"]["mean"].get<double>(),
                  th["transverse_um"]["error"].get<double>(),
                  th["energy_pN_nm"]["mean"].get<double>(),
                  static_cast<long long>(th["steps"].get<int64_t>()), th["wall_s"].get<double>());
    csv << line;
    if (progress)
      std::fprintf(
          stderr,
          "md-check: F = %g pN: CGMD 300 K, %lld steps, %.1f s: axial %.4f +- %.4f um "
          "(Newton %+.2f%%), transverse %.4f +- %.4f um (%+.2f%%); mean shape: axial "
          "%+.2f%%, transverse %+.2f%%; <U> - U_Newton = %.3f (n_dof/2) kB T\n",
          F, static_cast<long long>(th["steps"].get<int64_t>()), th["wall_s"].get<double>(),
          th["axial_um"]["mean"].get<double>(), th["axial_um"]["error"].get<double>(),
          100 * th["axial_um"]["rel_diff_from_newton"].get<double>(),
          th["transverse_um"]["mean"].get<double>(), th["transverse_um"]["error"].get<double>(),
          100 * th["transverse_um"]["rel_diff_from_newton"].get<double>(),
          100 * th["mean_shape"]["axial_rel_diff_from_newton"].get<double>(),
          100 * th["mean_shape"]["transverse_rel_diff_from_newton"].get<double>(),
          th["potential_excess_per_half_kBT_dof"].get<double>());
    forces.push_back(j);
    write_atomically(dir + "/md_check.csv", [&](std::ostream& os) { os << csv.str(); });
  }
  return {{"vertices", start.topology.num_vertices()}, {"forces", forces}};
}

const std::vector<Setting<MdCheckSettings>>& md_check_settings() {
  using S = MdCheckSettings;
  static const std::vector<Setting<S>> table = [] {
    ERYTHRO_SETTINGS_TABLE(
        std::vector<Setting<S>> t = {
            {.key = "forces_pN",
             .flag = "--forces",
             .member = &S::forces_pN,
             .unit = "pN",
             .help = "total tweezers forces F, one check each",
             .lo = 0},
            {.key = "newton_residual_pN",
             .flag = "--newton-residual",
             .member = &S::newton_residual_pN,
             .unit = "pN",
             .help = "RMS force residual of the Newton reference",
             .lo = 0,
             .lo_open = true},
            {.key = "damped_residual_pN",
             .flag = "--damped-residual",
             .member = &S::damped_residual_pN,
             .unit = "pN",
             .help = "the damped CGMD run and FIRE stop at this RMS force residual ...",
             .lo = 0,
             .lo_open = true},
            {.key = "damped_max_steps",
             .flag = "--damped-max-steps",
             .member = &S::damped_max_steps,
             .unit = "",
             .help = "... or after this many steps",
             .lo = 1,
             .hi = 1e12},
            {.key = "accuracy",
             .flag = "--accuracy",
             .member = &S::accuracy,
             .unit = "",
             .help = "time to solution: until the diameters are within this (relative) of Newton's "
                     "for good",
             .lo = 0,
             .lo_open = true,
             .hi = 1,
             .hi_open = true},
            {.key = "thermal_steps",
             .flag = "--thermal-steps",
             .member = &S::thermal_steps,
             .unit = "",
             .help = "steps of each thermal run",
             .lo = 1,
             .hi = 1e12},
            {.key = "thermal_start",
             .flag = "--thermal-start",
             .member = &S::thermal_start,
             .unit = "",
             .help =
                 "where each thermal run starts: unloaded (the F = 0 shape, the load switched on "
                 "in MD) or loaded (Newton's minimum at F)",
             .choices = {"unloaded", "loaded"}},
            {.key = "equilibration_steps",
             .flag = "--equilibration",
             .member = &S::equilibration_steps,
             .unit = "",
             .help = "steps of each thermal run not averaged (below thermal_steps)",
             .lo = 0,
             .hi = 1e12,
             .unset = "thermal_steps / 4"},
        };)
    for (Setting<S>& e : cgmd_key_settings<S>()) t.push_back(std::move(e));
    ERYTHRO_SETTINGS_TABLE(t.push_back({.key = "plot",
                                        .flag = "--no-plot",
                                        .member = &S::plot,
                                        .unit = "",
                                        .help = "draw md_check.png (the flag: no figure)",
                                        .fingerprint = false});)
    return t;
  }();
  return table;
}

MdCheckSettings MdCheckSettings::resolved() const {
  MdCheckSettings s = *this;
  if (is_unset(s.equilibration_steps)) s.equilibration_steps = s.thermal_steps / 4;
  return s;
}

NetworkSpec md_check_network() {
  NetworkSpec spec;
  spec.level = 4;
  spec.vertices = 1793;
  return spec;
}

namespace {
// The rules across keys (each key's own range is its table entry's); the message names the
// scene, if any.
void check_across_keys(const MdCheckStudy& study) {
  const MdCheckSettings s = study.settings.resolved();
  const std::string where = study.scene.empty() ? "" : study.scene + ": ";
  if (s.forces_pN.empty()) throw Error(where + "md_check.forces_pN is empty");
  if (s.equilibration_steps >= s.thermal_steps)
    throw Error(where + "md_check.equilibration_steps (" + std::to_string(s.equilibration_steps) +
                ") must be below md_check.thermal_steps (" + std::to_string(s.thermal_steps) + ")");
}
}  // namespace

nlohmann::json MdCheckStudy::to_json() const {
  check_across_keys(*this);
  nlohmann::json j = {
      {"study", "md-check"},
      {"network", network.describe()},
      {"parameters",  // before coarse-graining
       studies::to_json(with_start_reference(network, parameters, reference_chosen))}};
  j.update(settings_json(md_check_settings(), settings.resolved()));
  return network.with_units(j);
}

nlohmann::json run_md_check(const MdCheckStudy& study, const std::string& dir, bool quiet,
                            const GivenStart* given) {
  const MdCheckSettings s = study.settings.resolved();
  check_settings(md_check_settings(), s, "md_check.");
  check_across_keys(study);
  if (!quiet)
    std::fprintf(stderr, "md-check: %s\n",
                 (given ? given->name : study.network.describe()).c_str());
  const StudyStart start =
      study_start(study.network, study.parameters, study.reference_chosen, given);
  nlohmann::json j =
      md_check(start.network.surface, start.network.reference, start.parameters, s, dir, !quiet);
  j["settings"] = study.to_json();
  j["coarse_grained"] = start.network.coarse_grain;
  if (!study.scene.empty()) j["scene"] = study.scene;
  write_atomically(dir + "/md_check.json", [&](std::ostream& os) { os << j.dump(2) << '\n'; });
  if (!quiet)
    std::fprintf(stderr, "md-check: wrote %s/md_check.csv and md_check.json\n", dir.c_str());
  return j;
}

}  // namespace erythro::studies
