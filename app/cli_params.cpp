#include "app/cli_params.hpp"

#include <cmath>
#include <optional>

#include "base/error.hpp"
#include "core/link_laws.hpp"
#include "core/link_table.hpp"

namespace erythro::app {

void ParameterFlags::add_to(CLI::App& app, Scope scope) {
  network_ = scope == Scope::network;
  for (const ParameterKey& k : parameter_keys()) {
    if (k.network_only && !network_) continue;
    CLI::Option* o = nullptr;
    if (k.kind == ParameterKey::Kind::number || k.kind == ParameterKey::Kind::integer)
      o = app.add_option(k.flag(), numbers_[k.key], k.help());
    else
      o = app.add_option(k.flag(), names_[k.key], k.help());
    if (!k.choices.empty()) o->check(CLI::IsMember(k.choices));
    options_[k.key] = o->group("Model parameters");
  }
}

void add_reference_mesh_option(CLI::App& app, std::string& reference_mesh) {
  app.add_option("--reference-mesh", reference_mesh,
                 "geometry that sets the desired area and volume and the per-link reference "
                 "[the mesh itself]");
}

void MeshUnitFlags::add_to(CLI::App& app) {
  unit_option_ =
      app.add_option("--mesh-units", unit_, "length unit of the mesh files: nm, um or m [nm]")
          ->check(CLI::IsMember({"nm", "um", "m"}))
          ->group("Mesh files");
  area_option_ = app.add_option("--scale-to-area", area_um2_,
                                "scale the mesh files so that the mesh has this total area "
                                "(um^2), for dimensionless meshes; excludes --mesh-units")
                     ->check(positive("--scale-to-area"))
                     ->group("Mesh files");
  app.add_flag("--skip-scale-check", skip_,
               "run even if the mesh's scale does not fit the model (mean link against L0, or "
               "area against a red cell's)")
      ->group("Mesh files");
}

MeshUnits MeshUnitFlags::apply(MeshUnits u, bool reads_file) const {
  const bool unit = unit_option_ && unit_option_->count() > 0;
  const bool area = area_option_ && area_option_->count() > 0;
  // A flag replaces the scene's choice of scale, whichever kind it is.
  if (unit) u = {unit_, std::nullopt, u.skip_scale_check};
  if (area) u = {std::nullopt, area_um2_, u.skip_scale_check};
  if (unit && area)
    throw Error("--mesh-units and --scale-to-area exclude each other (the area sets the scale)");
  if (skip_) u.skip_scale_check = true;
  u.validate("mesh units");
  if (!reads_file && (u.unit || u.scale_to_area_um2))
    throw Error(
        "a mesh unit or scale-to-area applies to network files, and this run reads none (its "
        "network is generated)");
  return u;
}

void NetworkFlags::add_to(CLI::App& app, Input input) {
  const char* formats = "network file (.off, .ply, .obj, .stl, .vtk or .vtp) ";
  if (input == Input::positional) {
    options_["mesh"] = app.add_option(
        "mesh", values_.mesh,
        std::string(formats) + "[the default network: the paper's, on the biconcave surface]");
  } else {
    options_["mesh"] = app.add_option("--mesh", values_.mesh,
                                      std::string("spherical ") + formats +
                                          "[generated: the paper's construction on the sphere]");
  }
  units_.add_to(app);
  if (input == Input::positional)
    options_["reference_mesh"] = app.add_option("--reference-mesh", values_.reference_mesh,
                                                "geometry that sets the desired area and volume "
                                                "and the per-link reference [the mesh itself]");
  options_["level"] = app.add_option("--level", values_.level,
                                     "generated network: icosahedron level before decimation [6]")
                          ->check(CLI::Range(1, 8));
  options_["vertices"] = app.add_option("--vertices", values_.vertices,
                                        "generated network: vertices kept [28673, the paper's]")
                             ->check(CLI::PositiveNumber);
  options_["seed"] =
      app.add_option("--seed", values_.seed, "generated network: decimation seed [1]");
  if (input == Input::positional)
    options_["shape"] = app.add_option("--shape", values_.shape,
                                       "generated network: sphere or biconcave [biconcave]")
                            ->check(CLI::IsMember({"sphere", "biconcave"}));
}

NetworkSpec NetworkFlags::resolve(const Scene& scene, NetworkSpec defaults) const {
  NetworkSpec spec = NetworkSpec::from_scene(scene, std::move(defaults));
  auto given = [&](const char* name) {
    const auto it = options_.find(name);
    return it != options_.end() && it->second->count() > 0;
  };
  if (given("mesh")) spec.mesh = values_.mesh;
  if (given("reference_mesh")) spec.reference_mesh = values_.reference_mesh;
  if (given("level")) spec.level = values_.level;
  if (given("vertices")) spec.vertices = values_.vertices;
  if (given("seed")) spec.seed = values_.seed;
  if (given("shape")) spec.shape = values_.shape;
  spec.units = units_.apply(spec.units, !spec.mesh.empty());
  return spec;
}

Stopping StoppingFlags::resolve(const Scene& scene, const std::string& table) const {
  Stopping s;
  if (!table.empty()) read_settings(stopping_settings(), scene, table, s);
  flags_.apply(s);
  s.residual_alone(scene, table, flags_.given("accuracy"), flags_.given("residual_pN"));
  return s;
}

void add_network_input_options(CLI::App& app, std::string& reference_mesh, double& tweezers_force) {
  add_reference_mesh_option(app, reference_mesh);
  app.add_option("--tweezers-force", tweezers_force,
                 "total optical-tweezers force F (pN) on the 5% of vertices at largest and "
                 "smallest x [0]");
}

bool ParameterFlags::given(const std::string& flag) const {
  for (const auto& [key, option] : options_)
    if (parameter_key(key).flag() == flag) return option->count() > 0;
  return false;
}

core::Parameters ParameterFlags::resolve(const Scene& scene) const {
  ParameterOverrides given;
  for (const auto& [key, option] : options_) {
    if (option->count() == 0) continue;
    if (numbers_.count(key))
      given[key] = numbers_.at(key);
    else
      given[key] = names_.at(key);
  }
  return resolve_parameters(scene, given, default_preset_, network_);
}

void StudyFlags::add_to(CLI::App& app, const std::string& study, const std::string& example) {
  study_ = study;
  app.add_option("--out", out, "output directory")->required();
  app.add_option(
      "--scene", scene_file,
      "scene file (TOML, study = \"" + study + "\", e.g. " + example + "); flags override it");
  app.add_flag("--dry-run", dry_run,
               "check the scene and flags, print the resolved settings as JSON, run nothing");
  app.add_flag("--quiet", quiet, "no progress lines on stderr");
}

Scene StudyFlags::scene() const {
  Scene scene = scene_file.empty() ? Scene() : Scene::read(scene_file);
  scene.expect_study(study_);
  return scene;
}

CLI::Validator positive(const std::string& what) {
  return CLI::Validator(
      [what](std::string& text) -> std::string {
        double v;
        if (!CLI::detail::lexical_cast(text, v)) return "'" + text + "' is not a number";
        if (!(std::isfinite(v) && v > 0))
          return "value " + text + " is out of range: must be positive (" + what + ")";
        return {};
      },
      "POSITIVE");
}

}  // namespace erythro::app
