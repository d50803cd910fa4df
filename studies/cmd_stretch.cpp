// erythro stretch MESH --out DIR: the optical-tweezers force ramp of the paper (Figs. 6-8) on a
// given network, solved quasi-statically at each load step (warm-started; Newton by default,
// reusing its symbolic factorization across steps). Writes DIR/tweezers.csv after every step.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "core/energy.hpp"
#include "mesh/atomic_file.hpp"
#include "mesh/error.hpp"
#include "mesh/io.hpp"
#include "studies/cli_params.hpp"
#include "studies/commands.hpp"
#include "studies/experiment.hpp"
#include "studies/network.hpp"
#include "studies/relax.hpp"

namespace erythro::studies {

namespace {

// Axial diameter |x_max(N+) - x_min(N-)| over the loaded vertices, and transverse diameter
// 2 max sqrt(y^2 + z^2) about the centre of mass (paper, Figs. 6-8), in um.
struct Diameters {
  double axial_um, transverse_um;
};
Diameters diameters(const mesh::Points& x, const std::vector<core::PointLoad>& loads) {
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

}  // namespace

Action add_stretch_command(CLI::App& app) {
  struct Options {
    std::string mesh, reference_mesh, out, solver = "newton", experiment;
    double force_max = 200, residual = 1e-4;
    int steps = 10;
    std::vector<double> snapshots;
    bool quiet = false;
    ParameterFlags flags;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "stretch",
      "Optical-tweezers force ramp (paper Figs. 6-8) on a network: quasi-static "
      "equilibrium at each load step; writes DIR/tweezers.csv and tweezers.json");
  cmd->add_option("mesh", o->mesh, "network file (.off or .ply), the unloaded cell")->required();
  cmd->add_option("--out", o->out, "output directory")->required();
  cmd->add_option("--force-max", o->force_max, "largest total force F (pN) [200]")
      ->check(positive("--force-max"));
  cmd->add_option("--steps", o->steps, "load steps after F = 0, evenly spaced to --force-max [10]")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--snapshots", o->snapshots,
                  "forces (pN) at which to write DIR/stretch_<F>pN.vtp, comma-separated [none]")
      ->delimiter(',');
  cmd->add_option("--solver", o->solver, "newton or lbfgs [newton]")
      ->check(CLI::IsMember({"newton", "lbfgs"}));
  cmd->add_option("--residual", o->residual, "RMS force residual per step (pN) [1e-4]")
      ->check(positive("--residual"));
  add_reference_mesh_option(*cmd, o->reference_mesh);
  cmd->add_option("--experiment", o->experiment,
                  "tweezers data to compare with (CSV: force_pN, axial_um, axial_err_um, "
                  "transverse_um, transverse_err_um; e.g. studies/data/mills2004_tweezers.csv); "
                  "writes DIR/experiment.csv [none]");
  cmd->add_flag("--quiet", o->quiet, "no progress lines on stderr");
  o->flags.add_to(*cmd);
  return [o] {
    const core::Parameters params = o->flags.resolve();
    // Read first: a bad file fails before any computation.
    const std::vector<TweezersPoint> experiment =
        o->experiment.empty() ? std::vector<TweezersPoint>{} : read_tweezers_csv(o->experiment);
    NetworkInput in = read_network(o->mesh, o->reference_mesh, 0.0);
    mesh::Surface& s = in.surface;
    // The loaded vertices are chosen once, at the start (the 5% at each end along x).
    const std::vector<core::PointLoad> unit = core::tweezers_loads(s.x, 1.0);
    {
      const core::Energy e0(s.topology, params, in.reference);
      if (!e0.evaluate(s.x).feasible)
        throw Error(o->mesh + ": the start is outside the energy's domain: " +
                    core::describe_infeasibility(e0, s.x));
    }
    std::filesystem::create_directories(o->out);
    const std::string dir = o->out + "/";
    RelaxSettings settings;
    settings.solver = solver_from_string(o->solver);
    settings.tolerances.residual_rms_pN = o->residual;
    minimizers::Newton newton;  // one solver: its symbolic factorization serves every step
    std::ostringstream csv;
    csv << "step,force_pN,axial_um,transverse_um,energy_pN_nm,residual_rms_pN,residual_max_pN,"
           "iterations,wall_s,stop_reason\n";
    nlohmann::json steps = nlohmann::json::array();
    bool all_converged = true;
    std::vector<TweezersPoint> curve;
    for (int k = 0; k <= o->steps; ++k) {
      const double F = o->force_max * k / o->steps;
      std::vector<core::PointLoad> loads = unit;
      for (auto& l : loads) l.force *= F;
      const core::Energy energy(s.topology, params, in.reference, loads);
      const minimizers::Report r = relax(energy, s.x, settings, &newton);
      all_converged = all_converged && minimizers::converged(r.stop);
      const Diameters d = diameters(s.x, unit);  // N+ and N- by the sign of the unit load
      curve.push_back({F, d.axial_um, 0.0, d.transverse_um, 0.0});
      char line[512];
      std::snprintf(line, sizeof line, "%d,%.10g,%.10g,%.10g,%.12g,%.6g,%.6g,%d,%.6g,%s\n", k, F,
                    d.axial_um, d.transverse_um, r.energy, r.residual_rms_pN, r.residual_max_pN,
                    r.iterations, r.wall_s, minimizers::to_string(r.stop));
      csv << line;
      nlohmann::json j = relax_summary(energy, s.x, r);
      j.erase("parameters");
      j["step"] = k;
      j["force_pN"] = F;
      j["axial_um"] = d.axial_um;
      j["transverse_um"] = d.transverse_um;
      steps.push_back(j);
      // After every step, so that an interrupted ramp leaves the steps done.
      write_atomically(dir + "tweezers.csv", [&](std::ostream& os) { os << csv.str(); });
      for (double snap : o->snapshots)
        if (std::abs(snap - F) <= 1e-9 * std::max(1.0, o->force_max)) {
          mesh::Points g;
          energy.evaluate(s.x, &g);
          const mesh::Points force = -g;
          char name[64];
          std::snprintf(name, sizeof name, "stretch_%gpN.vtp", F);
          mesh::write_vtp(dir + name, s,
                          {{"force_pN", 3, {force.data(), force.data() + force.size()}}});
        }
      if (!o->quiet)
        std::fprintf(
            stderr,
            "stretch: F = %7.2f pN  axial %.4f um  transverse %.4f um  %s in %d steps, %.2f s\n", F,
            d.axial_um, d.transverse_um, minimizers::to_string(r.stop), r.iterations, r.wall_s);
    }
    nlohmann::json out = {{"mesh", o->mesh},
                          {"parameters", to_json(params)},
                          {"loaded_vertices_per_end", unit.size() / 2},
                          {"steps", steps}};
    if (!experiment.empty()) {
      // Model against experiment at each experimental force inside the ramp.
      const std::vector<Comparison> cmp = compare(curve, experiment);
      std::ostringstream ec;
      ec << "force_pN,axial_exp_um,axial_err_um,axial_model_um,axial_diff_um,transverse_exp_um,"
            "transverse_err_um,transverse_model_um,transverse_diff_um\n";
      double sa = 0, st = 0;
      nlohmann::json points = nlohmann::json::array();
      std::fprintf(stderr,
                   "stretch: against %s\n  F (pN)   axial exp / model (um)     "
                   "transverse exp / model (um)\n",
                   o->experiment.c_str());
      for (const Comparison& c : cmp) {
        const TweezersPoint& e = c.experiment;
        const double da = c.axial_model_um - e.axial_um,
                     dt = c.transverse_model_um - e.transverse_um;
        sa += da * da;
        st += dt * dt;
        char line[400];
        std::snprintf(line, sizeof line, "%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n",
                      e.force_pN, e.axial_um, e.axial_err_um, c.axial_model_um, da, e.transverse_um,
                      e.transverse_err_um, c.transverse_model_um, dt);
        ec << line;
        std::fprintf(stderr, "  %6.1f   %5.2f +- %4.2f / %5.2f      %5.2f +- %4.2f / %5.2f\n",
                     e.force_pN, e.axial_um, e.axial_err_um, c.axial_model_um, e.transverse_um,
                     e.transverse_err_um, c.transverse_model_um);
        points.push_back(
            {{"force_pN", e.force_pN}, {"axial_diff_um", da}, {"transverse_diff_um", dt}});
      }
      const double n = std::max<double>(1, cmp.size());
      out["experiment"] = {{"file", o->experiment},
                           {"compared_points", cmp.size()},
                           {"rms_axial_diff_um", std::sqrt(sa / n)},
                           {"rms_transverse_diff_um", std::sqrt(st / n)},
                           {"points", points}};
      write_atomically(dir + "experiment.csv", [&](std::ostream& os) { os << ec.str(); });
    }
    write_atomically(dir + "tweezers.json", [&](std::ostream& os) { os << out.dump(2) << '\n'; });
    std::fprintf(stderr, "stretch: wrote %stweezers.csv and tweezers.json\n", dir.c_str());
    return all_converged ? 0 : 4;
  };
}

}  // namespace erythro::studies
