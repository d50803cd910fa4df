#include "studies/relax_study.hpp"

#include <algorithm>
#include <filesystem>
#include <iostream>

#include "base/atomic_file.hpp"
#include "base/error.hpp"
#include "core/parameter_derivatives.hpp"
#include "mesh/io.hpp"
#include "minimizers/sensitivity.hpp"
#include "studies/network.hpp"
#include "studies/observables.hpp"
#include "studies/report.hpp"
#include "studies/tweezers.hpp"

namespace erythro::studies {

const std::vector<Setting<RelaxRunSettings>>& relax_run_settings() {
  using S = RelaxRunSettings;
  ERYTHRO_SETTINGS_TABLE(
      static const std::vector<Setting<S>> table = {
          {.key = "tweezers_force_pN",
           .flag = "--tweezers-force",
           .member = &S::tweezers_force_pN,
           .unit = "pN",
           .help =
               "total optical-tweezers force F on the 5% of vertices at largest and smallest x"},
          {.key = "solver",
           .flag = "--solver",
           .member = &S::solver,
           .unit = "",
           .help = "newton (CHOLMOD), lbfgs (NLopt), fire (damped MD) or cgmd (the paper's damped "
                   "CGMD, T0 = 0)",
           .choices = solver_names()},
          {.key = "newton",
           .flag = "--newton",
           .member = &S::newton,
           .unit = "",
           .help = "Newton's globalization: trust-region (Steihaug-Toint CG) or "
                   "levenberg-marquardt (line search)",
           .choices = {"trust-region", "levenberg-marquardt"}},
          {.key = "residual_max_pN",
           .flag = "--residual-max",
           .member = &S::residual_max_pN,
           .unit = "pN",
           .help = "... and the largest vertex force at most this (inf: no limit)",
           .lo = 0,
           .lo_open = true,
           .infinite_ok = true},
          {.key = "energy_rel",
           .flag = "--energy-rel",
           .member = &S::energy_rel,
           .unit = "",
           .help =
               "also stop when an iteration changes the energy by at most this, relative (0: off)",
           .lo = 0},
          {.key = "max_iterations",
           .flag = "--max-iterations",
           .member = &S::max_iterations,
           .unit = "",
           .help = "iteration limit (energy evaluations for lbfgs)",
           .lo = 1,
           .hi = 1e9},
          {.key = "time_limit_s",
           .flag = "--time-limit",
           .member = &S::time_limit_s,
           .unit = "s",
           .help = "wall-time limit (inf: none)",
           .lo = 0,
           .lo_open = true,
           .infinite_ok = true},
          {.key = "lbfgs_memory",
           .flag = "--lbfgs-memory",
           .member = &S::lbfgs_memory,
           .unit = "",
           .help = "L-BFGS correction pairs kept",
           .lo = 1,
           .hi = 1000},
          {.key = "sensitivities",
           .flag = "--sensitivities",
           .member = &S::sensitivities,
           .unit = "",
           .help = "parameters whose derivatives of the shape's observables summary.json reports "
                   "(implicit-function theorem; force needs --tweezers-force)",
           .choices = sensitivity_names()},
      };)
  return table;
}

namespace {
RelaxSettings relax_settings(const RelaxStudy& study, bool quiet) {
  const RelaxRunSettings& s = study.settings;
  RelaxSettings r;
  r.tolerances.residual_max_pN = s.residual_max_pN;
  r.tolerances.energy_rel = s.energy_rel;
  r.tolerances.max_iterations = s.max_iterations;
  r.tolerances.max_wall_s = s.time_limit_s;
  r.lbfgs_memory = s.lbfgs_memory;
  study.stopping.apply_to(r);
  r.solver = solver_from_string(s.solver);
  if (s.newton == "levenberg-marquardt")
    r.globalization = minimizers::Globalization::levenberg_marquardt;
  if (!quiet) r.log = &std::cerr;
  return r;
}

// summary.json's "sensitivities": per parameter its value and, at a verified minimum, the
// derivatives of the shape's observables per unit of its flag (null elsewhere).
nlohmann::json sensitivities_json(const core::Energy& energy, const mesh::Points& reference,
                                  const mesh::Points& x, const RelaxStudy& study,
                                  const minimizers::Report& report, bool coarse_grain,
                                  double mean_link_nm,
                                  std::vector<std::pair<std::string, mesh::Points>>& tangents) {
  const RelaxRunSettings& s = study.settings;
  const double F = s.tweezers_force_pN;
  nlohmann::json j = nlohmann::json::object();
  const bool minimum = report.minimum == minimizers::Minimum::verified;
  minimizers::EquilibriumSensitivity ift;
  if (minimum) ift.prepare(minimizers::EnergyProblem(energy), minimizers::flat(x));
  const CellGoal goal(energy, CellGoal::Set::shape);
  std::array<mesh::Points, core::kNumTerms> g_terms;
  if (minimum) g_terms = core::term_gradients(energy, reference, x);
  std::vector<core::PointLoad> unit = energy.loads();  // per pN of the total force
  for (auto& l : unit) l.force /= F;
  for (const SensitivityParameter& p :
       sensitivity_parameters(s.sensitivities, study.parameters, coarse_grain, mean_link_nm)) {
    nlohmann::json e = {{"value", p.name == "force" ? F : p.value}};
    if (minimum) {
      const core::ParameterDerivative d = flag_derivative(energy, reference, x, unit, p);
      const auto sol = ift.solve(minimizers::flat(d.gradient));
      tangents.push_back({p.name, minimizers::points(sol.dx)});
      // Each term's explicit part plus g_term . dx/dtheta (their sum is the explicit parts':
      // the gradients cancel at the equilibrium).
      core::EnergyTerms dE = d.energy;
      for (int t = 0; t < core::kNumTerms; ++t)
        dE.value[t] += g_terms[t].cwiseProduct(tangents.back().second).sum();
      e["d_energy_pN_nm"] = energy_json(dE);
      for (const auto& [name, d] : directional_derivatives(goal, minimizers::flat(x), sol.dx))
        e["d_" + name] = d;
      e["solve_residual"] = sol.residual;
    }
    j[p.name] = e;
  }
  return j;
}

void write_outputs(const RelaxOutcome& o, const std::string& out) {
  std::filesystem::create_directories(out);
  const std::string dir = out + "/";
  mesh::write_ply(dir + "relaxed.ply", o.relaxed);
  std::vector<mesh::Field> fields = {
      {"force_pN", 3, {o.force.data(), o.force.data() + o.force.size()}}};
  for (const auto& [name, dx] : o.tangents)
    fields.push_back({"dx_d" + name, 3, {dx.data(), dx.data() + dx.size()}});
  mesh::write_vtp(dir + "relaxed.vtp", o.relaxed, fields);
  write_atomically(dir + "summary.json",
                   [&](std::ostream& os) { os << o.summary.dump(2) << '\n'; });
}
}  // namespace

RelaxOutcome relax_network(NetworkInput in, const RelaxStudy& study, bool coarse_grain, bool quiet,
                           std::function<bool()> stop) {
  check_settings(relax_run_settings(), study.settings, "relax.");
  const auto& names = study.settings.sensitivities;
  if (std::find(names.begin(), names.end(), "force") != names.end() &&
      !(study.settings.tweezers_force_pN > 0))
    throw Error("relax.sensitivities: 'force' needs a tweezers force (--tweezers-force)");
  core::Parameters params = study.parameters;
  RelaxOutcome o{{}, {}, std::move(in.surface), {}, false};
  mesh::Surface& s = o.relaxed;
  const double mean_link = mean_link_length(s);  // of the start: what coarse-graining uses
  if (coarse_grain) params = params.coarse_grained(mean_link);
  check_input_scale(s.topology, s.x, in.reference, study.mesh, study.reference_mesh, params,
                    coarse_grain, study.units);
  const core::Energy energy(s.topology, params, in.reference, std::move(in.loads));
  if (!energy.evaluate(s.x).feasible)
    throw Error(study.mesh + ": the start is outside the energy's domain: " +
                core::describe_infeasibility(energy, s.x));
  RelaxSettings settings = relax_settings(study, quiet);
  settings.stop = std::move(stop);
  o.report = relax(energy, s.x, settings);
  o.summary = relax_summary(energy, s.x, o.report);
  o.summary["mesh"] = study.mesh;
  o.summary["stopping"] = study.stopping.to_json();
  o.summary.update(study.units.to_json());
  if (!names.empty())
    o.summary["sensitivities"] = sensitivities_json(energy, in.reference, s.x, study, o.report,
                                                    coarse_grain, mean_link, o.tangents);
  o.self_intersecting = o.summary["self_intersecting"].get<bool>();
  mesh::Points g;
  energy.evaluate(s.x, &g);
  o.force = -g;
  return o;
}

RelaxOutcome run_relax(const RelaxStudy& study, const std::string& out, bool quiet) {
  NetworkInput in =
      read_network(study.mesh, study.reference_mesh, study.settings.tweezers_force_pN, study.units);
  RelaxOutcome o = relax_network(std::move(in), study, false, quiet);
  if (!out.empty()) write_outputs(o, out);
  return o;
}

}  // namespace erythro::studies
