#include "studies/stretch.hpp"

#include <filesystem>
#include <sstream>

#include "base/atomic_file.hpp"
#include "base/error.hpp"
#include "core/parameter_derivatives.hpp"
#include "studies/checkpoint.hpp"
#include "studies/experiment.hpp"
#include "studies/interrupt.hpp"
#include "studies/parameter_settings.hpp"

namespace erythro::studies {

const std::vector<Setting<StretchSettings>>& stretch_settings() {
  using S = StretchSettings;
  ERYTHRO_SETTINGS_TABLE(
      static const std::vector<Setting<S>> table = {
          {.key = "force_max_pN",
           .flag = "--force-max",
           .member = &S::force_max_pN,
           .unit = "pN",
           .help = "largest total force F",
           .lo = 0,
           .lo_open = true},
          {.key = "steps",
           .flag = "--steps",
           .member = &S::steps,
           .unit = "",
           .help = "load steps after F = 0, evenly spaced",
           .lo = 1,
           .hi = 100000},
          {.key = "snapshots_pN",
           .flag = "--snapshots",
           .member = &S::snapshots_pN,
           .unit = "pN",
           .help = "forces at which to write DIR/stretch_<F>pN.vtp and cross sections",
           .lo = 0},
          {.key = "solver",
           .flag = "--solver",
           .member = &S::solver,
           .unit = "",
           .help = "the minimizer of each load step",
           .choices = solver_names()},
          {.key = "experiment",
           .flag = "--experiment",
           .member = &S::experiment,
           .unit = "",
           .help = "tweezers data to compare with (CSV: force_pN, axial_um, axial_err_um, "
                   "transverse_um, transverse_err_um; e.g. studies/data/mills2004_tweezers.csv); "
                   "writes DIR/experiment.csv",
           .is_file = true,
           .fingerprint = false},
          {.key = "bending_models",
           .flag = "--bending-models",
           .member = &S::bending_models,
           .unit = "",
           .help = "run the ramp once per bending model and compare them at the snapshot forces "
                   "(paper Fig. 7; none: the parameters' bending)",
           .choices = {"eq4", "eq15"},
           .fingerprint = false},
          {.key = "sensitivities",
           .flag = "--sensitivities",
           .member = &S::sensitivities,
           .unit = "",
           .help = "parameters whose derivatives of the diameters every load step reports, by "
                   "the implicit-function theorem, per unit of the parameter's flag: writes "
                   "DIR/sensitivities.csv",
           .choices = sensitivity_names()},
          {.key = "plot",
           .flag = "--no-plot",
           .member = &S::plot,
           .unit = "",
           .help = "draw the PNG figures (the flag: no figures)",
           .fingerprint = false},
      };)
  return table;
}

nlohmann::json StretchStudy::to_json() const {
  const std::vector<TweezersPoint> experiment = settings.experiment.empty()
                                                    ? std::vector<TweezersPoint>{}
                                                    : read_tweezers_csv(settings.experiment);
  nlohmann::json j = {{"study", "stretch"},
                      {"network", network.describe()},
                      {"parameters", studies::to_json(parameters)},  // before coarse-graining
                      {"stopping", stopping.to_json()},
                      {"experiment_points", experiment.size()}};
  j.update(settings_json(stretch_settings(), settings));
  return network.with_units(j);
}

namespace {
// The cross sections of shape x at force F, as rows of sections.csv.
void write_sections(std::ostream& os, const std::string& model, double F,
                    const mesh::Topology& topology, const mesh::Points& x) {
  char prefix[64];
  std::snprintf(prefix, sizeof prefix, "%s,%g", model.c_str(), F);
  write_sections_csv(os, prefix, {topology, x});
}
const char* kSectionsHeader = "bending,force_pN,plane,u0_um,v0_um,u1_um,v1_um\n";

// Paper Fig. 7: how far apart the shapes of the two models are at each snapshot force both
// have, each about its own centre of mass (the loads fix no position).
nlohmann::json compare_bending_models(const StretchResult& r, const mesh::Surface& start,
                                      std::ostream& sections, bool print) {
  const std::string &ma = r.models[0], &mb = r.models[1];
  const auto unit = core::tweezers_loads(start.x, 1.0);
  nlohmann::json cmp = nlohmann::json::array();
  for (const auto& [F, xa] : r.ramps.at(ma).snapshots) {
    const auto it = r.ramps.at(mb).snapshots.find(F);
    if (it == r.ramps.at(mb).snapshots.end()) continue;
    const mesh::Points& xb = it->second;
    const mesh::Points da = xa.colwise() - xa.rowwise().mean();
    const mesh::Points db = xb.colwise() - xb.rowwise().mean();
    const Eigen::VectorXd dist = (da - db).colwise().norm().transpose();
    const Diameters ga = tweezers_diameters(xa, unit), gb = tweezers_diameters(xb, unit);
    cmp.push_back({{"force_pN", F},
                   {"max_vertex_distance_nm", dist.maxCoeff()},
                   {"mean_vertex_distance_nm", dist.mean()},
                   {ma, {{"axial_um", ga.axial_um}, {"transverse_um", ga.transverse_um}}},
                   {mb, {{"axial_um", gb.axial_um}, {"transverse_um", gb.transverse_um}}},
                   {"axial_diff_um", gb.axial_um - ga.axial_um},
                   {"transverse_diff_um", gb.transverse_um - ga.transverse_um}});
    write_sections(sections, ma, F, start.topology, xa);
    write_sections(sections, mb, F, start.topology, xb);
    if (print)
      std::printf(
          "%s vs %s at %g pN: vertices apart by %.1f nm max, %.1f nm mean; axial %.4f vs %.4f "
          "um, transverse %.4f vs %.4f um\n",
          ma.c_str(), mb.c_str(), F, dist.maxCoeff(), dist.mean(), ga.axial_um, gb.axial_um,
          ga.transverse_um, gb.transverse_um);
  }
  return cmp;
}

// What a ramp is: a resumed ramp must be the same one (docs/cli.md).
nlohmann::json fingerprint(const StretchStudy& study, const std::string& name,
                           const StartNetwork& start, const core::Parameters& p) {
  nlohmann::json f = {{"network", name},
                      {"reference_mesh", study.network.reference_mesh},
                      {"start", positions_hash(start.surface.x)},
                      {"vertices", start.surface.topology.num_vertices()},
                      {"parameters", to_json(p)},
                      {"stopping", study.stopping.to_json()},
                      {"mesh_input", study.network.units_json()}};
  f.update(settings_json(stretch_settings(), study.settings, true));
  return f;
}

// tweezers.json and sections.csv of one model's ramp; returns tweezers.json's content.
nlohmann::json write_ramp_outputs(const StretchStudy& study, const std::string& name,
                                  const StartNetwork& start, const core::Parameters& p,
                                  const std::string& model, const RampResult& r,
                                  const std::vector<TweezersPoint>& experiment,
                                  const std::string& dir, bool quiet) {
  nlohmann::json out = {
      {"network", name},
      {"vertices", start.surface.topology.num_vertices()},
      {"coarse_grained", start.coarse_grain},
      {"parameters", to_json(p)},
      {"loaded_vertices_per_end", core::tweezers_loads(start.surface.x, 1.0).size() / 2},
      {"completed", r.completed()},
      {"interrupted", r.interrupted},
      {"resumed_steps", r.resumed_steps},
      {"steps", r.steps}};
  out.update(study.network.units_json());
  if (!study.scene.empty()) out["scene"] = study.scene;
  if (!experiment.empty())
    out["experiment"] =
        compare_with_experiment(r.curve, experiment, study.settings.experiment, dir, !quiet);
  write_atomically(dir + "/tweezers.json", [&](std::ostream& os) { os << out.dump(2) << '\n'; });
  std::ostringstream sec;
  sec << kSectionsHeader;
  for (const auto& [F, x] : r.snapshots) write_sections(sec, model, F, start.surface.topology, x);
  if (!r.snapshots.empty())
    write_atomically(dir + "/sections.csv", [&](std::ostream& os) { os << sec.str(); });
  if (!quiet)
    std::fprintf(stderr, "stretch: wrote %s/tweezers.csv and tweezers.json\n", dir.c_str());
  return out;
}
}  // namespace

StretchResult run_stretch(const StretchStudy& study, const std::string& out, bool resume,
                          bool quiet, const GivenStart* given) {
  const StretchSettings& ss = study.settings;
  check_settings(stretch_settings(), ss, "stretch.");
  RampSettings rs;
  rs.force_max_pN = ss.force_max_pN;
  rs.steps = ss.steps;
  rs.snapshots_pN = ss.snapshots_pN;
  rs.relax.solver = solver_from_string(ss.solver);
  study.stopping.apply_to(rs.relax);
  rs.progress = !quiet;
  // Read first: a bad file fails before any computation.
  const std::vector<TweezersPoint> experiment =
      ss.experiment.empty() ? std::vector<TweezersPoint>{} : read_tweezers_csv(ss.experiment);
  const std::string name = given ? given->name : study.network.describe();
  if (!quiet) std::fprintf(stderr, "stretch: %s\n", name.c_str());
  StudyStart begun = study_start(study.network, study.parameters, study.reference_chosen, given);
  StartNetwork& start = begun.network;
  const core::Parameters& params = begun.parameters;
  rs.sensitivities = sensitivity_parameters(ss.sensitivities, study.parameters, start.coarse_grain,
                                            start.mean_link_nm);
  const core::Energy e0(start.surface.topology, params, start.reference);
  if (!e0.evaluate(start.surface.x).feasible)
    throw Error(name + ": the start is outside the energy's domain: " +
                core::describe_infeasibility(e0, start.surface.x));

  StretchResult result;
  result.start = start.surface;
  result.models = ss.bending_models;
  if (result.models.empty()) result.models = {core::to_string(params.bending)};
  std::filesystem::create_directories(out);
  for (const std::string& model : result.models) {
    core::Parameters p = params;
    p.bending = model == "eq15" ? core::BendingModel::eq15 : core::BendingModel::eq4;
    const std::string dir = result.models.size() > 1 ? out + "/" + model : out;
    std::filesystem::create_directories(dir);
    rs.label = "stretch " + model + ": ";
    RampResult r = tweezers_ramp(start.surface, start.reference, p, rs, dir, resume,
                                 fingerprint(study, name, start, p));
    result.summaries[model] =
        write_ramp_outputs(study, name, start, p, model, r, experiment, dir, quiet);
    result.converged = result.converged && r.converged;
    result.dirs[model] = dir;
    const bool stopped = r.interrupted;
    result.ramps.emplace(model, std::move(r));
    if (stopped) {
      result.interrupted = true;  // no further models
      return result;
    }
  }
  if (result.models.size() > 1) {
    std::ostringstream sec;
    sec << kSectionsHeader;
    result.comparison = compare_bending_models(result, start.surface, sec, !quiet);
    const nlohmann::json j = {
        {"models", result.models}, {"network", name}, {"comparison", result.comparison}};
    write_atomically(out + "/bending_comparison.json",
                     [&](std::ostream& os) { os << j.dump(2) << '\n'; });
    write_atomically(out + "/sections.csv", [&](std::ostream& os) { os << sec.str(); });
  }
  return result;
}

}  // namespace erythro::studies
