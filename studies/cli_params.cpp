#include "studies/cli_params.hpp"

#include <cmath>
#include <optional>

#include "core/link_laws.hpp"
#include "core/link_table.hpp"
#include "mesh/error.hpp"

namespace erythro::studies {

namespace {
// flag, help (with the unit), and whether the flag needs a closed network.
struct NumericFlag {
  const char* flag;
  const char* help;
  bool network_only;
};
const NumericFlag kNumericFlags[] = {
    {"--L0", "equilibrium link length L0 (nm) [75]; p keeps the preset's p/L0 unless --p is given",
     false},
    {"--lmax-ratio", "contour length ratio Lmax/L0 [3.17]", false},
    {"--p", "persistence length p (nm) [7.5 tweezers, 5.625 deflation]", false},
    {"--q", "exponent q of the plaquette term C_q/A^q (Eq. 7) [1]", false},
    {"--k-bend", "bending constant k_bend of Eq. 4 (kBT) [200 tweezers, 69 deflation]", false},
    {"--theta0", "spontaneous angle theta0 (degrees) [1 tweezers, 0 deflation]", false},
    {"--k-surface", "surface constraint prefactor k_surface (Eq. 3) [600]", true},
    {"--k-volume", "volume constraint prefactor k_volume (Eq. 2) [600]", true},
    {"--area", "desired total area A_desired (nm^2) [the mesh's own]", true},
    {"--volume", "desired volume Omega_desired (nm^3) [the mesh's own]", true},
    {"--scale-wlc", "scale of the WLC link term (0 = off) [1]", false},
    {"--scale-plaquette", "scale of the plaquette term (0 = off) [1]", false},
    {"--scale-bending", "scale of the bending term (0 = off) [1]", false},
    {"--scale-surface", "scale of the surface constraint (0 = off) [1]", true},
    {"--scale-volume", "scale of the volume constraint (0 = off) [1]", true},
    {"--scale-inplane", "scale of both in-plane terms, WLC and plaquette [1]", false},
    {"--fene-k", "FENE spring constant k (pN/nm) [matched to the WLC's shear modulus]", false},
    {"--hardening-onset", "wlc_hardening: onset L_h / L0 [1]", false},
    {"--hardening-beta", "wlc_hardening: stiffening strength beta (units of kBT/p) [87]", false},
    {"--hardening-exponent", "wlc_hardening: exponent n, integer 3 to 12 [4]", false},
};
}  // namespace

void ParameterFlags::add_to(CLI::App& app, Scope scope) {
  const bool network = scope == Scope::network;
  options_["--preset"] =
      app.add_option("--preset", preset_,
                     "paper parameter set: tweezers (Fig. 6) or deflation (Fig. 5) [" +
                         default_preset_ + "]")
          ->check(CLI::IsMember({"tweezers", "deflation"}))
          ->group("Model parameters");
  for (const auto& f : kNumericFlags)
    if (network || !f.network_only)
      options_[f.flag] = app.add_option(f.flag, values_[f.flag], f.help)->group("Model parameters");
  options_["--link-law"] =
      app.add_option("--link-law", link_law_,
                     "spectrin link law: wlc (Eqs. 8-9), fene, wlc_hardening or tabulated [wlc]")
          ->check(CLI::IsMember({"wlc", "fene", "wlc_hardening", "tabulated"}))
          ->group("Model parameters");
  options_["--link-table"] =
      app.add_option("--link-table", link_table_,
                     "tabulated link law: force-extension CSV (extension_nm, force_pN)")
          ->group("Model parameters");
  if (!network) return;
  options_["--bending"] = app.add_option("--bending", bending_, "bending energy: eq4 or eq15 [eq4]")
                              ->check(CLI::IsMember({"eq4", "eq15"}))
                              ->group("Model parameters");
  options_["--reference"] =
      app.add_option("--reference", reference_,
                     "in-plane reference: global (one L0) or per_link (each link's own length in "
                     "the reference geometry: the input mesh, or --reference-mesh) [global]")
          ->check(CLI::IsMember({"global", "per_link"}))
          ->group("Model parameters");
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

void NetworkFlags::add_to(CLI::App& app) {
  options_["mesh"] = app.add_option("mesh", values_.mesh,
                                    "network file (.off, .ply, .obj, .stl, .vtk or .vtp) [the "
                                    "default network: the paper's, on the biconcave surface]");
  units_.add_to(app);
  options_["reference_mesh"] = app.add_option("--reference-mesh", values_.reference_mesh,
                                              "geometry that sets the desired area and volume and "
                                              "the per-link reference [the mesh itself]");
  options_["level"] = app.add_option("--level", values_.level,
                                     "default network: icosahedron level before decimation [6]")
                          ->check(CLI::Range(1, 8));
  options_["vertices"] = app.add_option("--vertices", values_.vertices,
                                        "default network: vertices kept [28673, the paper's]")
                             ->check(CLI::PositiveNumber);
  options_["seed"] = app.add_option("--seed", values_.seed, "default network: decimation seed [1]");
  options_["shape"] =
      app.add_option("--shape", values_.shape, "default network: sphere or biconcave [biconcave]")
          ->check(CLI::IsMember({"sphere", "biconcave"}));
}

NetworkSpec NetworkFlags::resolve(const Scene& scene, NetworkSpec defaults) const {
  NetworkSpec spec = NetworkSpec::from_scene(scene, std::move(defaults));
  auto given = [&](const char* name) { return options_.at(name)->count() > 0; };
  if (given("mesh")) spec.mesh = values_.mesh;
  if (given("reference_mesh")) spec.reference_mesh = values_.reference_mesh;
  if (given("level")) spec.level = values_.level;
  if (given("vertices")) spec.vertices = values_.vertices;
  if (given("seed")) spec.seed = values_.seed;
  if (given("shape")) spec.shape = values_.shape;
  spec.units = units_.apply(spec.units, !spec.mesh.empty());
  return spec;
}

void StoppingFlags::add_to(CLI::App& app) {
  options_["accuracy"] =
      app.add_option("--accuracy", values_.accuracy,
                     "stop when every reported number's error estimate is at most this, "
                     "relative (0: off) [1e-4]")
          ->check(CLI::Range(0.0, 1.0));
  options_["residual"] = app.add_option("--residual", values_.residual_pN,
                                        "stop when the RMS vertex force is at most this (pN); "
                                        "alone, instead of --accuracy [off]")
                             ->check(positive("--residual"));
  options_["decrement"] = app.add_option("--decrement", values_.decrement_kBT,
                                         "... and the Newton decrement (the energy still to "
                                         "gain) at most this (kBT) [off]")
                              ->check(positive("--decrement"));
  options_["no_verify"] = app.add_flag("--no-verify", no_verify_,
                                       "skip the check that the end state is a local minimum "
                                       "(outputs say unverified)");
}

Stopping StoppingFlags::resolve(const Scene& scene, const std::string& table) const {
  Stopping s;
  auto given = [&](const char* name) { return options_.at(name)->count() > 0; };
  auto key = [&](const char* name) { return table + "." + name; };
  bool accuracy_set = given("accuracy"), residual_set = given("residual");
  if (!table.empty()) {
    if (auto v = scene.number(key("accuracy"))) {
      if (!(*v >= 0 && *v < 1))
        throw Error(scene.where(key("accuracy")) + ": " + key("accuracy") +
                    " must be in [0, 1), not " + std::to_string(*v));
      s.accuracy = *v, accuracy_set = true;
    }
    if (auto v = scene.number(key("residual_pN"))) {
      if (!(*v > 0))
        throw Error(scene.where(key("residual_pN")) + ": " + key("residual_pN") +
                    " must be positive");
      s.residual_pN = *v, residual_set = true;
    }
    if (auto v = scene.number(key("decrement_kBT"))) {
      if (!(*v > 0))
        throw Error(scene.where(key("decrement_kBT")) + ": " + key("decrement_kBT") +
                    " must be positive");
      s.decrement_kBT = *v;
    }
    if (auto v = scene.boolean(key("verify"))) s.verify = *v;
  }
  if (given("accuracy")) s.accuracy = values_.accuracy;
  if (given("residual")) s.residual_pN = values_.residual_pN;
  if (given("decrement")) s.decrement_kBT = values_.decrement_kBT;
  if (no_verify_) s.verify = false;
  if (residual_set && !accuracy_set) s.accuracy = 0;
  return s;
}

void add_network_input_options(CLI::App& app, std::string& reference_mesh, double& tweezers_force) {
  add_reference_mesh_option(app, reference_mesh);
  app.add_option("--tweezers-force", tweezers_force,
                 "total optical-tweezers force F (pN) on the 5% of vertices at largest and "
                 "smallest x [0]");
}

bool ParameterFlags::given(const std::string& flag) const {
  const auto it = options_.find(flag);
  return it != options_.end() && it->second->count() > 0;
}

std::string ParameterFlags::scene_key(const std::string& flag) {
  std::string k = flag.substr(2);
  for (char& c : k)
    if (c == '-') c = '_';
  return "parameters." + k;
}

core::Parameters ParameterFlags::resolve(const Scene& scene) const {
  // Each value: the flag if given, else the scene's [parameters] key, else the preset's.
  auto given = [&](const char* flag) {
    const auto it = options_.find(flag);
    return it != options_.end() && it->second->count() > 0;
  };
  // The scene is read even where a flag overrides it, so that its key counts as known.
  auto text = [&](const char* flag, const std::string& from_flag) -> std::optional<std::string> {
    const std::optional<std::string> from_scene = scene.string(scene_key(flag));
    return given(flag) ? from_flag : from_scene;
  };
  auto value = [&](const char* flag) -> std::optional<double> {
    if (!options_.count(flag)) return std::nullopt;  // not a flag of this command
    const std::optional<double> from_scene = scene.number(scene_key(flag));
    return given(flag) ? std::optional<double>(values_.at(flag)) : from_scene;
  };
  const std::string preset = text("--preset", preset_).value_or(default_preset_);
  if (preset != "tweezers" && preset != "deflation")
    throw Error(scene.where("parameters.preset") +
                ": parameters.preset must be \"tweezers\" or \"deflation\", not \"" + preset +
                "\"");
  core::Parameters p =
      preset == "deflation" ? core::Parameters::deflation() : core::Parameters::tweezers();
  // p scales with L0 in the paper's sets (p = 0.1 L0 or 0.075 L0): a new L0 alone keeps p/L0.
  if (auto v = value("--L0")) {
    const double ratio = p.p_nm / p.L0_nm;
    p.L0_nm = *v;
    p.p_nm = ratio * p.L0_nm;
  }
  if (auto v = value("--lmax-ratio")) p.lmax_ratio = *v;
  if (auto v = value("--p")) p.p_nm = *v;
  if (auto v = value("--q")) p.q = *v;
  if (auto v = value("--k-bend")) p.k_bend_kBT = *v;
  if (auto v = value("--theta0")) p.theta0_deg = *v;
  if (auto v = value("--k-surface")) p.k_surface = *v;
  if (auto v = value("--k-volume")) p.k_volume = *v;
  if (auto v = value("--area")) p.area_desired_nm2 = *v;
  if (auto v = value("--volume")) p.volume_desired_nm3 = *v;
  if (auto v = value("--scale-inplane")) p.scale_wlc = p.scale_plaquette = *v;
  if (auto v = value("--scale-wlc")) p.scale_wlc = *v;
  if (auto v = value("--scale-plaquette")) p.scale_plaquette = *v;
  if (auto v = value("--scale-bending")) p.scale_bending = *v;
  if (auto v = value("--scale-surface")) p.scale_surface = *v;
  if (auto v = value("--scale-volume")) p.scale_volume = *v;
  if (auto v = value("--fene-k")) p.fene_k_pN_per_nm = *v;
  if (auto v = value("--hardening-onset")) p.hardening_onset_ratio = *v;
  if (auto v = value("--hardening-beta")) p.hardening_beta = *v;
  if (auto v = value("--hardening-exponent")) {
    if (*v != std::round(*v))
      throw Error("--hardening-exponent must be an integer, not " + std::to_string(*v));
    p.hardening_exponent = static_cast<int>(*v);
  }
  if (auto l = text("--link-law", link_law_)) {
    const std::optional<core::LinkLaw> law = core::link_law_from_string(*l);
    if (!law)
      throw Error(scene.where("parameters.link_law") +
                  ": parameters.link_law must be wlc, fene, wlc_hardening or "
                  "tabulated, not \"" +
                  *l + "\"");
    p.link_law = *law;
  }
  {
    // A table path from the scene is relative to the scene file.
    const std::optional<std::string> from_scene = scene.file("parameters.link_table");
    const std::optional<std::string> table =
        given("--link-table") ? std::optional<std::string>(link_table_) : from_scene;
    if (table) p.link_table = core::read_link_table_csv(*table);
    if (p.link_law == core::LinkLaw::tabulated && !p.link_table)
      throw Error("--link-law tabulated needs a force-extension table (--link-table FILE)");
  }
  if (options_.count("--bending"))
    if (auto b = text("--bending", bending_)) {
      if (*b != "eq4" && *b != "eq15")
        throw Error(scene.where("parameters.bending") +
                    ": parameters.bending must be \"eq4\" or \"eq15\", not \"" + *b + "\"");
      p.bending = *b == "eq15" ? core::BendingModel::eq15 : core::BendingModel::eq4;
    }
  if (options_.count("--reference"))
    if (auto r = text("--reference", reference_)) {
      if (*r != "global" && *r != "per_link")
        throw Error(scene.where("parameters.reference") +
                    ": parameters.reference must be \"global\" or \"per_link\", not \"" + *r +
                    "\"");
      p.reference = *r == "per_link" ? core::Reference::per_link : core::Reference::global;
    }
  try {
    p.validate();
  } catch (const Error& e) {
    if (scene.empty()) throw;
    // An out-of-range value from the scene is named at its line. validate() names the parameter
    // as "parameter NAME = ...", NAME the scene key's (parameters.NAME) but for the two keys
    // that set fields of other names.
    const std::string what = e.what();
    for (const auto& [flag, option] : options_) {
      if (flag.rfind("--", 0) != 0 || option->count() > 0) continue;  // a flag set it
      const std::string key = scene_key(flag);
      std::string name = key.substr(std::string("parameters.").size());
      if (name == "hardening_onset") name = "hardening_onset_ratio";
      if (name == "scale_inplane") name = "scale_wlc";
      const std::string at = scene.where(key);
      if (at != scene.path() && what.rfind("parameter " + name + " = ", 0) == 0)
        throw Error(at + ": " + what);
    }
    throw Error(what + " (flags and " + scene.path() + ")");
  }
  return p;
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

nlohmann::json to_json(const core::Parameters& p) {
  nlohmann::json j = {{"L0_nm", p.L0_nm},
                      {"lmax_ratio", p.lmax_ratio},
                      {"lmax_nm", p.lmax_nm()},
                      {"p_nm", p.p_nm},
                      {"q", p.q},
                      {"k_bend_kBT", p.k_bend_kBT},
                      {"theta0_deg", p.theta0_deg},
                      {"k_surface", p.k_surface},
                      {"k_volume", p.k_volume},
                      {"bending", core::to_string(p.bending)},
                      {"link_law", core::to_string(p.link_law)},
                      {"reference", core::to_string(p.reference)},
                      {"scale",
                       {{"wlc", p.scale_wlc},
                        {"plaquette", p.scale_plaquette},
                        {"bending", p.scale_bending},
                        {"surface", p.scale_surface},
                        {"volume", p.scale_volume}}}};
  if (p.link_law == core::LinkLaw::fene)
    j["fene_k_pN_per_nm"] = p.fene_k_pN_per_nm ? *p.fene_k_pN_per_nm : core::fene_matched_k(p);
  if (p.link_law == core::LinkLaw::wlc_hardening)
    j["hardening"] = {{"onset_ratio", p.hardening_onset_ratio},
                      {"beta", p.hardening_beta},
                      {"exponent", p.hardening_exponent}};
  if (p.link_law == core::LinkLaw::tabulated) j["link_table_scale"] = p.link_table_scale;
  if (p.area_desired_nm2) j["area_desired_nm2"] = *p.area_desired_nm2;
  if (p.volume_desired_nm3) j["volume_desired_nm3"] = *p.volume_desired_nm3;
  return j;
}

}  // namespace erythro::studies
