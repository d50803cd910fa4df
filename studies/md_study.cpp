#include "studies/md_study.hpp"

#include <cstdio>
#include <filesystem>

#include "base/atomic_file.hpp"
#include "base/error.hpp"
#include "core/energy.hpp"
#include "studies/parameter_settings.hpp"
#include "studies/relax.hpp"
#include "studies/report.hpp"

namespace erythro::studies {

const std::vector<Setting<MdSettings>>& md_settings() {
  using S = MdSettings;
  static const std::vector<Setting<S>> table = [] {
    ERYTHRO_SETTINGS_TABLE(
        std::vector<Setting<S>> t = {
            {.key = "steps",
             .flag = "--steps",
             .member = &S::steps,
             .unit = "",
             .help = "total time steps; a resumed run counts the steps already done",
             .lo = 0,
             .hi = 1e12,
             .fingerprint = false},
            {.key = "tweezers_force_pN",
             .flag = "--tweezers-force",
             .member = &S::tweezers_force_pN,
             .unit = "pN",
             .help = "total optical-tweezers force F on the 5% of vertices at each end along x",
             .lo = 0},
            {.key = "relax",
             .flag = "--relax",
             .member = &S::relax,
             .unit = "",
             .help = "the start: none (the network as given), unloaded (Newton at F = 0 first; the "
                     "load then acts in MD, the paper's way), loaded (Newton at F: MD samples the "
                     "fluctuations about the quasi-static minimum)",
             .choices = {"none", "unloaded", "loaded"}},
            {.key = "residual_pN",
             .flag = "--residual",
             .member = &S::residual_pN,
             .unit = "pN",
             .help = "RMS force residual of that Newton relaxation",
             .lo = 0,
             .lo_open = true},
        };)
    for (Setting<S>& e : cgmd_key_settings<S>()) t.push_back(std::move(e));
    ERYTHRO_SETTINGS_TABLE(const std::vector<Setting<S>> rest = {
                               {.key = "initial_temperature_K",
                                .flag = "--initial-temperature",
                                .member = &S::initial_temperature_K,
                                .unit = "K",
                                .help = "temperature of the Maxwell-Boltzmann start velocities",
                                .lo = 0,
                                .unset = "T0"},
                               {.key = "checkpoint_every",
                                .flag = "--checkpoint-every",
                                .member = &S::checkpoint_every,
                                .unit = "",
                                .help = "steps between checkpoints and md.csv rewrites",
                                .lo = 1,
                                .hi = 1e12,
                                .fingerprint = false},
                               {.key = "equilibration_steps",
                                .flag = "--equilibration",
                                .member = &S::equilibration_steps,
                                .unit = "",
                                .help = "samples from this step on are averaged",
                                .lo = 0,
                                .hi = 1e12,
                                .fingerprint = false,
                                .unset = "half the run"},
                               {.key = "plot",
                                .flag = "--no-plot",
                                .member = &S::plot,
                                .unit = "",
                                .help = "draw md.png (the flag: no figure)",
                                .fingerprint = false},
                           };)
    t.insert(t.end(), rest.begin(), rest.end());
    return t;
  }();
  return table;
}

MdSettings MdSettings::resolved() const {
  MdSettings s = *this;
  if (is_unset(s.initial_temperature_K)) s.initial_temperature_K = s.temperature_K;
  return s;
}

nlohmann::json MdStudy::to_json() const {
  nlohmann::json j = {
      {"study", "md"},
      {"network", network.describe()},
      {"parameters",  // before coarse-graining
       studies::to_json(with_start_reference(network, parameters, reference_chosen))}};
  j.update(settings_json(md_settings(), settings.resolved()));
  return network.with_units(j);
}

namespace {
// What the run is: a resumed run must be the same one (its step count, checkpoint interval and
// averaging window may differ).
nlohmann::json fingerprint(const MdStudy& study, const std::string& name,
                           const core::Parameters& p) {
  nlohmann::json f = {{"network", name}, {"parameters", to_json(p)}};
  f.update(settings_json(md_settings(), study.settings.resolved(), true));
  return study.network.with_units(f);
}

MdRunSettings run_settings(const MdSettings& s, bool quiet) {
  MdRunSettings run;
  run.cgmd = s.cgmd();
  run.cgmd.initial_temperature_K = s.initial_temperature_K;
  run.steps = s.steps;
  run.sample_every = s.sample_every;
  run.checkpoint_every = s.checkpoint_every;
  run.equilibration_steps = s.equilibration_steps;  // unset (-1): the second half
  run.progress = !quiet;
  return run;
}

// Newton from the start at F = 0 ("unloaded") or under the run's load ("loaded"); returns its
// report (null for "none").
nlohmann::json relax_start(const MdSettings& s, StudyStart& start, const core::Energy& loaded,
                           bool quiet) {
  if (s.relax == "none") return nullptr;
  RelaxSettings rs;
  rs.tolerances.residual_rms_pN = s.residual_pN;
  mesh::Surface& surface = start.network.surface;
  const core::Energy unloaded(surface.topology, start.parameters, start.network.reference);
  const minimizers::Report r = relax(s.relax == "loaded" ? loaded : unloaded, surface.x, rs);
  if (!quiet)
    std::fprintf(stderr, "md: Newton relaxation (%s): %s, %d iterations, %.1f s\n", s.relax.c_str(),
                 r.message.c_str(), r.iterations, r.wall_s);
  if (!minimizers::converged(r))
    throw Error("md: the Newton relaxation of the start did not converge: " + r.message);
  return report_json(r);
}
}  // namespace

MdStudyResult run_md_study(const MdStudy& study, const std::string& dir, bool resume, bool quiet,
                           const GivenStart* given) {
  const MdSettings s = study.settings.resolved();
  check_settings(md_settings(), s, "md.");
  const std::string name = given ? given->name : study.network.describe();
  if (!quiet) std::fprintf(stderr, "md: %s\n", name.c_str());
  StudyStart start = study_start(study.network, study.parameters, study.reference_chosen, given);
  mesh::Surface& surface = start.network.surface;
  // The loaded vertices: the 5% at each end along x of the network as given (as the stretch
  // study chooses them).
  const std::vector<core::PointLoad> loads =
      s.tweezers_force_pN > 0 ? core::tweezers_loads(surface.x, s.tweezers_force_pN)
                              : std::vector<core::PointLoad>{};
  const core::Energy energy(surface.topology, start.parameters, start.network.reference, loads);
  if (!energy.evaluate(surface.x).feasible)
    throw Error(name + ": the start is outside the energy's domain: " +
                core::describe_infeasibility(energy, surface.x));
  std::filesystem::create_directories(dir);
  // Relaxed on a resume too (deterministic, so the same start): a free cell's samples are
  // turned back onto it (studies/md.hpp).
  const nlohmann::json relaxation = relax_start(s, start, energy, quiet);
  MdStudyResult r{run_md(energy, surface, run_settings(s, quiet), dir, resume,
                         fingerprint(study, name, start.parameters)),
                  surface, !loads.empty()};
  nlohmann::json& summary = r.md.summary;
  summary["vertices"] = surface.topology.num_vertices();
  summary["coarse_grained"] = start.network.coarse_grain;
  if (!relaxation.is_null()) summary["relaxation"] = relaxation;
  if (!study.scene.empty()) summary["scene"] = study.scene;
  write_atomically(dir + "/md.json", [&](std::ostream& os) { os << summary.dump(2) << '\n'; });
  return r;
}

}  // namespace erythro::studies
