// The solvers and studies: erythro.relax (studies::relax, as `erythro relax`), the tweezers
// ramp (studies::tweezers_ramp, as `erythro stretch`), the calibration (studies::run_calibration,
// as `erythro calibrate`), the deflation study (studies::run_deflation, as `erythro deflate`),
// CGMD, fig4 and the generator. Each releases the GIL while it runs and turns Ctrl-C into
// KeyboardInterrupt.
#include <pybind11/stl.h>

#include <filesystem>
#include <iostream>
#include <random>

#include "base/error.hpp"
#include "bindings.hpp"
#include "convert.hpp"
#include "inputs.hpp"
#include "mesh/io.hpp"
#include "studies/calibration.hpp"
#include "studies/deflation.hpp"
#include "studies/experiment.hpp"
#include "studies/fig4.hpp"
#include "studies/generate.hpp"
#include "studies/interrupt.hpp"
#include "studies/md_check.hpp"
#include "studies/md_study.hpp"
#include "studies/relax_study.hpp"
#include "studies/settings.hpp"
#include "studies/stretch.hpp"
#include "studies/tweezers.hpp"

namespace erythro::python {

namespace {

namespace fs = std::filesystem;

// The output directory of a study: `out`, or a fresh temporary one removed afterwards (the
// studies write their results there as they go).
class OutputDir {
 public:
  explicit OutputDir(const std::optional<std::string>& out) {
    if (out) {
      path_ = *out;
    } else {
      std::random_device rd;
      path_ =
          (fs::temp_directory_path() / ("erythro-" + std::to_string(rd()) + std::to_string(rd())))
              .string();
      temporary_ = true;
    }
    fs::create_directories(path_);
  }
  ~OutputDir() {
    std::error_code ec;
    if (temporary_) fs::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  bool temporary_ = false;
};

// The start network of a study: the `mesh` keyword (a Mesh or a file), else the scene's
// [network] and the generator keywords over `defaults`. Returns the spec (for describe()) with
// the start; `in_memory` says the start came from a Mesh object.
struct Start {
  studies::NetworkSpec spec;
  studies::StartNetwork network;
  std::string source;  // what messages call it
  bool from_file_or_mesh = false;
};

studies::MeshUnits units_over(const py::dict& options, studies::MeshUnits u) {
  const auto unit = optional_option<std::string>(options, "mesh_units");
  const auto area = optional_option<double>(options, "scale_to_area_um2");
  if (unit && area)
    throw Error("mesh_units and scale_to_area_um2 exclude each other (the area sets the scale)");
  if (unit) u = {unit, std::nullopt, u.skip_scale_check};
  if (area) u = {std::nullopt, area, u.skip_scale_check};
  if (optional_option<bool>(options, "skip_scale_check").value_or(false)) u.skip_scale_check = true;
  u.validate("mesh units");
  return u;
}

studies::NetworkSpec network_spec(const py::dict& options, const studies::Scene& scene,
                                  studies::NetworkSpec defaults) {
  studies::NetworkSpec spec = studies::NetworkSpec::from_scene(scene, std::move(defaults));
  if (auto v = optional_option<int>(options, "level")) spec.level = *v;
  if (auto v = optional_option<int>(options, "vertices")) spec.vertices = *v;
  if (auto v = optional_option<uint64_t>(options, "seed")) spec.seed = *v;
  if (auto v = optional_option<std::string>(options, "shape")) spec.shape = *v;
  if (auto v = optional_option<bool>(options, "coarse_grain")) spec.coarse_grain = *v;
  if (spec.shape != "sphere" && spec.shape != "biconcave")
    throw Error("shape must be \"sphere\" or \"biconcave\", not \"" + spec.shape + "\"");
  if (spec.level < 1 || spec.level > 8) throw Error("level must be 1 to 8");
  spec.units = units_over(options, spec.units);
  return spec;
}

Start start_network(const py::dict& options, const studies::Scene& scene,
                    studies::NetworkSpec defaults, double L0_nm) {
  Start s;
  s.spec = network_spec(options, scene, std::move(defaults));
  const py::handle mesh = options["mesh"];
  if (mesh.is_none()) {
    s.network = studies::make_network(s.spec, L0_nm);
    s.source = s.spec.describe();
    return s;
  }
  Input in = read_input(mesh, options["reference_mesh"], 0.0, s.spec.units);
  s.source = in.source;
  s.from_file_or_mesh = true;
  if (const auto path = as_path(mesh)) s.spec.mesh = *path;
  if (const auto path = as_path(options["reference_mesh"])) s.spec.reference_mesh = *path;
  s.network.surface = std::move(in.network.surface);
  s.network.reference = std::move(in.network.reference);
  s.network.coarse_grain = s.spec.coarse_grain.value_or(false);
  if (s.network.coarse_grain) s.network.mean_link_nm = studies::mean_link_length(s.network.surface);
  return s;
}

studies::Scene read_scene(const py::dict& options, const char* study) {
  const auto path = as_path(options["scene"]);
  if (!options["scene"].is_none() && !path) throw Error("scene: expected a path");
  studies::Scene scene = path ? studies::Scene::read(*path) : studies::Scene();
  scene.expect_study(study);
  return scene;
}

// Each keyword of a study's table given (not None) over `s`, checked by the table
// (studies/settings.hpp) as the program's flags are; a key qualified by its scene table is
// the keyword start_from (studies::keyword).
template <class S>
void apply_keywords(const std::vector<studies::Setting<S>>& table, const py::dict& options, S& s) {
  for (const studies::Setting<S>& e : table) {
    const std::string name = studies::keyword(e);
    if (!options.contains(name) || options[name.c_str()].is_none()) continue;
    const py::handle v = options[name.c_str()];
    std::visit(
        [&](auto m) {
          using T = std::decay_t<decltype(s.*m)>;
          try {
            if constexpr (std::is_same_v<T, std::string>) {
              const auto path = e.is_file ? as_path(v) : std::nullopt;
              s.*m = path ? *path : v.cast<std::string>();
            } else {
              s.*m = v.cast<T>();
            }
          } catch (const py::cast_error&) {
            const char* expected = std::is_same_v<T, std::string> ? "a string"
                                   : std::is_same_v<T, std::vector<std::string>>
                                       ? "a list of names"
                                       : "a number or list";
            throw Error(name + ": expected " + expected + ", got " + std::string(py::str(v)));
          }
        },
        e.member);
    studies::check_settings<S>({e}, s, "");
  }
}

// A study's settings (its [stretch] or [deflate] table): the scene's keys over the defaults
// of S, then the keywords over them.
template <class S>
S study_settings(const std::vector<studies::Setting<S>>& table, const studies::Scene& scene,
                 const std::string& study, const py::dict& options) {
  S s;
  studies::read_settings(table, scene, study, s);
  apply_keywords(table, options, s);
  return s;
}

// The stopping keys (studies::stopping_settings(), the program's --accuracy, ...): the scene's
// `<table>.<key>`, then the keywords; a residual given without an accuracy replaces the accuracy
// rule, as on the command line.
studies::Stopping stopping(const py::dict& options, const studies::Scene& scene,
                           const std::string& table) {
  studies::Stopping s = study_settings(studies::stopping_settings(), scene, table, options);
  auto given = [&](const char* key) { return options.contains(key) && !options[key].is_none(); };
  s.residual_alone(scene, table, given("accuracy"), given("residual_pN"));
  return s;
}

// erythro.relax: studies::relax_network, the program's relax on a network in memory, with the
// settings of its table (studies::relax_run_settings(), the flags of `erythro relax`).
py::dict relax_study(const py::handle& mesh, const py::dict& options, const py::dict& kw) {
  const studies::Scene no_scene;
  studies::RelaxStudy study;
  study.units = mesh_units(options);
  study.settings = study_settings(studies::relax_run_settings(), no_scene, "relax", options);
  Input in =
      read_input(mesh, options["reference_mesh"], study.settings.tweezers_force_pN, study.units);
  study.mesh = in.source;
  study.reference_mesh = in.reference_source;
  study.parameters = resolve_parameters(no_scene, merge_overrides(options["parameters"], kw));
  study.stopping = stopping(options, no_scene, "");
  const bool coarse_grain = option<bool>(options, "coarse_grain");
  const bool quiet = !option<bool>(options, "progress");
  studies::RelaxOutcome r = run_study("erythro.relax", [&] {
    return studies::relax_network(std::move(in.network), study, coarse_grain, quiet,
                                  studies::interrupted);
  });
  if (in.source == "mesh") r.summary.erase("mesh");  // not from a file
  py::dict out = to_python(r.summary);
  out["vertices"] = from_points(r.relaxed.x);
  out["triangles"] = from_triangles(r.relaxed.topology.triangles());
  out["relaxed"] = py::cast(r.relaxed);
  py::dict tangents;
  for (const auto& [name, dx] : r.tangents) tangents[py::str(name)] = from_points(dx);
  out["tangents"] = tangents;
  return out;
}

// Columns of rows as numpy arrays, by name.
template <class Row>
py::dict columns(const std::vector<Row>& rows,
                 std::initializer_list<std::pair<const char*, double Row::*>> members) {
  py::dict d;
  for (const auto& [name, m] : members) {
    py::array_t<double> a(static_cast<py::ssize_t>(rows.size()));
    for (size_t i = 0; i < rows.size(); ++i) a.mutable_at(i) = rows[i].*m;
    d[name] = a;
  }
  return d;
}

py::dict curve_arrays(const std::vector<studies::TweezersPoint>& curve) {
  using P = studies::TweezersPoint;
  return columns(curve, {{"force_pN", &P::force_pN},
                         {"axial_um", &P::axial_um},
                         {"axial_err_um", &P::axial_err_um},
                         {"transverse_um", &P::transverse_um},
                         {"transverse_err_um", &P::transverse_err_um}});
}

py::dict tweezers_study(const py::dict& options, const py::dict& kw) {
  const studies::Scene scene = read_scene(options, "stretch");
  studies::StretchStudy study;
  study.settings = study_settings(studies::stretch_settings(), scene, "stretch", options);
  study.settings.plot = false;  // figures are the caller's (examples/fig8.py)
  // One ramp per call: a scene's list of bending models (Fig. 7) is a loop for the caller.
  std::vector<std::string>& models = study.settings.bending_models;
  if (models.size() > 1)
    throw Error(scene.where("stretch.bending_models", "bending_models") +
                ": erythro.tweezers_ramp runs one bending model; call it once per model with "
                "bending=...");
  ParameterOverrides given = merge_overrides(options["parameters"], kw);
  if (models.size() == 1 && !given.count("bending")) given["bending"] = models.front();
  models.clear();
  study.parameters = resolve_parameters(scene, given, "tweezers");
  study.reference_chosen =
      given.count("reference") || scene.string("parameters.reference").has_value();
  study.stopping = stopping(options, scene, "stretch");
  study.scene = scene.path();
  Start start = start_network(options, scene, {}, study.parameters.L0_nm);
  study.network = start.spec;
  scene.check_known();
  const studies::GivenStart in_memory{start.network, start.source};
  const OutputDir dir(optional_option<std::string>(options, "out"));
  const studies::StretchResult r = run_study("erythro.tweezers_ramp", [&] {
    return studies::run_stretch(study, dir.path(), option<bool>(options, "resume"),
                                !option<bool>(options, "progress"),
                                start.from_file_or_mesh ? &in_memory : nullptr);
  });
  const std::string& model = r.models.front();
  const studies::RampResult& ramp = r.ramps.at(model);
  nlohmann::json j = r.summaries.at(model);
  j["converged"] = ramp.converged;
  py::dict out = to_python(j);
  out["curve"] = curve_arrays(ramp.curve);
  py::dict snapshots;
  for (const auto& [F, x] : ramp.snapshots) snapshots[py::float_(F)] = from_points(x);
  out["snapshots"] = snapshots;
  out["start"] = py::cast(r.start);
  out["triangles"] = from_triangles(r.start.topology.triangles());
  return out;
}

py::dict deflation_study(const py::dict& options, const py::dict& kw) {
  const studies::Scene scene = read_scene(options, "deflate");
  studies::DeflateStudy study;
  study.settings = study_settings(studies::deflate_settings(), scene, "deflate", options);
  study.settings.plot = false;
  study.stopping = stopping(options, scene, "deflate");
  study.parameters =
      resolve_parameters(scene, merge_overrides(options["parameters"], kw), "deflation");
  study.scene = scene.path();
  studies::NetworkSpec defaults;
  defaults.shape = "sphere";
  Start start = start_network(options, scene, defaults, study.parameters.L0_nm);
  study.network = start.spec;
  scene.check_known();
  const studies::GivenStart in_memory{start.network, start.source};
  const OutputDir dir(optional_option<std::string>(options, "out"));
  mesh::Surface sphere;
  const nlohmann::json j = run_study("erythro.deflation", [&] {
    return studies::run_deflate(study, dir.path(), !option<bool>(options, "progress"),
                                start.from_file_or_mesh ? &in_memory : nullptr, &sphere);
  });
  py::dict out = to_python(j);
  // Each branch's end state, from the mesh run_deflation wrote (binary PLY: exact).
  for (py::handle c : out["cases"].cast<py::list>()) {
    const std::string name = c["name"].cast<std::string>();
    for (py::handle b : c["branches"].cast<py::list>()) {
      const std::string stem = dir.path() + "/" + name + "_" + b["branch"].cast<std::string>();
      b["vertices"] = from_points(mesh::read_surface(stem + ".ply").x);
    }
  }
  out["sphere"] = py::cast(sphere);
  out["triangles"] = from_triangles(sphere.topology.triangles());
  return out;
}

// erythro.generate: studies::run_generate, as `erythro generate`; `settings` holds only keywords
// of its table (studies::generate_settings(): start_from, schedule_kT_start, ...).
py::dict generate_study(const py::dict& options, const py::dict& settings) {
  const auto& table = studies::generate_settings();
  for (const auto& [k, v] : settings) {
    const std::string name = py::str(k);
    if (std::none_of(table.begin(), table.end(),
                     [&](const auto& e) { return studies::keyword(e) == name; })) {
      std::string known;
      for (const auto& e : table) known += (known.empty() ? "" : ", ") + studies::keyword(e);
      throw Error("erythro.generate: unknown keyword '" + name + "' (known: " + known + ")");
    }
  }
  const studies::Scene scene = read_scene(options, "generate");
  const auto mesh = as_path(options["mesh"]);
  studies::GenerateStudy study = studies::GenerateStudy::from_scene(scene, mesh.value_or(""));
  apply_keywords(table, settings, study.settings);
  study.units = units_over(options, study.units);
  if (!study.settings.reads_mesh() && (study.units.unit || study.units.scale_to_area_um2))
    throw Error("mesh_units and scale_to_area_um2 apply to mesh files, and this study reads none");
  scene.check_known();
  const OutputDir dir(optional_option<std::string>(options, "out"));
  const studies::GenerateResult r = run_study("erythro.generate", [&] {
    return studies::run_generate(study, dir.path(), option<bool>(options, "progress"));
  });
  py::dict out = to_python(r.stats);
  out["mesh"] = py::cast(r.network);
  return out;
}

// erythro.fig4: studies::run_fig4, as `erythro fig4`, with the relaxed meshes it writes.
py::dict fig4_study(const py::dict& options, const py::dict& kw) {
  const studies::Scene no_scene;
  studies::Fig4Study study;
  study.settings = study_settings(studies::fig4_settings(), no_scene, "", options);
  study.units = mesh_units(options);
  const ParameterOverrides given = merge_overrides(options["parameters"], kw);
  study.parameters = resolve_parameters(no_scene, given);
  study.reference_chosen = given.count("reference") > 0;
  study.stopping = stopping(options, no_scene, "");
  const OutputDir dir(optional_option<std::string>(options, "out"));
  const nlohmann::json j = run_study("erythro.fig4", [&] {
    return studies::run_fig4(study, dir.path(), !option<bool>(options, "progress"));
  });
  py::dict out = to_python(j);
  for (const char* model : {"eq4", "eq15"})  // binary PLY: exact
    out[model].cast<py::dict>()["relaxed"] =
        py::cast(mesh::read_surface(dir.path() + "/fig4_" + model + ".ply"));
  return out;
}

// A study on a start network (md, md-check, calibrate) of the keywords: its settings (the
// keywords in `settings` over the scene's table `key`), the parameters (the tweezers set), its
// stopping rule if it has one, the network; returns the start for run_*.
template <class Study, class S>
Start network_study(const py::dict& options, const py::dict& settings, const py::dict& kw,
                    const std::vector<studies::Setting<S>>& table, const char* study_name,
                    const char* key, Study& study) {
  const studies::Scene scene = read_scene(options, study_name);
  study.settings = study_settings(table, scene, key, settings);
  study.settings.plot = false;  // figures are the caller's
  const ParameterOverrides given = merge_overrides(options["parameters"], kw);
  study.parameters = resolve_parameters(scene, given, "tweezers");
  study.reference_chosen =
      given.count("reference") || scene.string("parameters.reference").has_value();
  if constexpr (requires { study.stopping; }) study.stopping = stopping(options, scene, key);
  study.scene = scene.path();
  Start start = start_network(options, scene, study.network, study.parameters.L0_nm);
  study.network = start.spec;
  scene.check_known();
  return start;
}

// md.csv's columns as numpy arrays.
py::dict sample_arrays(const std::vector<studies::MdSample>& samples, bool loaded) {
  const auto n = static_cast<py::ssize_t>(samples.size());
  py::array_t<int64_t> step(n);
  py::array_t<double> t(n), T(n), U(n), K(n), res(n), ax(n), tr(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    const studies::MdSample& m = samples[i];
    step.mutable_at(i) = m.step, t.mutable_at(i) = m.time_ns, T.mutable_at(i) = m.temperature_K;
    U.mutable_at(i) = m.energy_pN_nm, K.mutable_at(i) = m.kinetic_pN_nm;
    res.mutable_at(i) = m.residual_rms_pN, ax.mutable_at(i) = m.axial_um;
    tr.mutable_at(i) = m.transverse_um;
  }
  py::dict d;
  d["step"] = step, d["time_ns"] = t, d["temperature_K"] = T, d["energy_pN_nm"] = U;
  d["kinetic_pN_nm"] = K, d["residual_rms_pN"] = res;
  if (loaded) d["axial_um"] = ax, d["transverse_um"] = tr;
  return d;
}

// erythro.md: studies::run_md_study, as `erythro md`.
py::dict md_study(const py::dict& options, const py::dict& kw) {
  studies::MdStudy study;
  Start start = network_study(options, options, kw, studies::md_settings(), "md", "md", study);
  const studies::GivenStart in_memory{start.network, start.source};
  const OutputDir dir(optional_option<std::string>(options, "out"));
  const studies::MdStudyResult r = run_study("erythro.md", [&] {
    return studies::run_md_study(study, dir.path(), option<bool>(options, "resume"),
                                 !option<bool>(options, "progress"),
                                 start.from_file_or_mesh ? &in_memory : nullptr);
  });
  py::dict out = to_python(r.md.summary);
  out["samples"] = sample_arrays(r.md.samples, r.loaded);
  out["final"] = from_points(minimizers::points(r.md.x));
  if (r.md.mean_x.size() > 0) out["mean"] = from_points(minimizers::points(r.md.mean_x));
  out["start"] = py::cast(r.start);
  out["triangles"] = from_triangles(r.start.topology.triangles());
  return out;
}

// erythro.md_check: studies::run_md_check, as `erythro md-check`.
py::dict md_check_study(const py::dict& options, const py::dict& kw) {
  studies::MdCheckStudy study;
  Start start = network_study(options, options, kw, studies::md_check_settings(), "md-check",
                              "md_check", study);
  const studies::GivenStart in_memory{start.network, start.source};
  const OutputDir dir(optional_option<std::string>(options, "out"));
  return to_python(run_study("erythro.md_check", [&] {
    return studies::run_md_check(study, dir.path(), !option<bool>(options, "progress"),
                                 start.from_file_or_mesh ? &in_memory : nullptr);
  }));
}

// erythro.calibrate: studies::run_calibration, as `erythro calibrate`. `settings` holds the
// [calibrate] keywords apart from `options`: its key `parameters` (what is fitted, Python's
// `fit`) would collide with the argument parameters=erythro.Parameters.
py::dict calibration_study(const py::dict& options, const py::dict& settings, const py::dict& kw) {
  studies::CalibrationStudy study;
  Start start = network_study(options, settings, kw, studies::calibration_settings(), "calibrate",
                              "calibrate", study);
  const studies::GivenStart in_memory{start.network, start.source};
  const OutputDir dir(optional_option<std::string>(options, "out"));
  const studies::CalibrationResult r = run_study("erythro.calibrate", [&] {
    return studies::run_calibration(study, dir.path(), !option<bool>(options, "progress"),
                                    start.from_file_or_mesh ? &in_memory : nullptr);
  });
  using P = studies::CalibratedPoint;
  py::dict out = to_python(r.summary);
  out["curve"] = columns(r.curve, {{"force_pN", &P::force_pN},
                                   {"axial_um", &P::axial_um},
                                   {"axial_sd_um", &P::axial_sd_um},
                                   {"transverse_um", &P::transverse_um},
                                   {"transverse_sd_um", &P::transverse_sd_um}});
  return out;
}

py::list read_experiment(const std::string& path) {
  py::list rows;
  for (const auto& p : studies::read_tweezers_csv(path)) {
    py::dict d;
    d["force_pN"] = p.force_pN, d["axial_um"] = p.axial_um, d["axial_err_um"] = p.axial_err_um;
    d["transverse_um"] = p.transverse_um, d["transverse_err_um"] = p.transverse_err_um;
    rows.append(d);
  }
  return rows;
}

}  // namespace

void bind_studies(py::module_& m) {
  m.def("_relax", &relax_study, py::arg("mesh"), py::arg("options"), py::arg("parameters"));
  m.def("_tweezers_ramp", &tweezers_study, py::arg("options"), py::arg("parameters"));
  m.def("_calibrate", &calibration_study, py::arg("options"), py::arg("settings"),
        py::arg("parameters"));
  m.def("_deflation", &deflation_study, py::arg("options"), py::arg("parameters"));
  m.def("_generate", &generate_study, py::arg("options"), py::arg("settings"));
  m.def("_fig4", &fig4_study, py::arg("options"), py::arg("parameters"));
  m.def("_md", &md_study, py::arg("options"), py::arg("parameters"));
  m.def("_md_check", &md_check_study, py::arg("options"), py::arg("parameters"));
  m.def("_read_experiment", &read_experiment, py::arg("path"));
  m.def(
      "tweezers_diameters",
      [](const py::handle& x, const py::handle& start, double fraction) {
        const mesh::Points s = to_points(start, "start");
        const mesh::Points p = to_points(x, "x", static_cast<int>(s.cols()));
        const studies::Diameters d =
            studies::tweezers_diameters(p, core::tweezers_loads(s, 1.0, fraction));
        return py::make_tuple(d.axial_um, d.transverse_um);
      },
      py::arg("x"), py::arg("start"), py::arg("fraction") = 0.05,
      "(axial_um, transverse_um) of positions x (N, 3), nm: the axial diameter over the loaded "
      "vertices (the `fraction` of vertices at largest and smallest x of `start`) and twice the "
      "largest distance from the x axis through the centre of mass (paper, Figs. 6-8).");
}

}  // namespace erythro::python
