#include "studies/cli_params.hpp"

#include <cmath>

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
};
}  // namespace

void ParameterFlags::add_to(CLI::App& app, Scope scope) {
  const bool network = scope == Scope::network;
  app.add_option("--preset", preset_,
                 "paper parameter set: tweezers (Fig. 6) or deflation (Fig. 5)")
      ->check(CLI::IsMember({"tweezers", "deflation"}))
      ->group("Model parameters");
  for (const auto& f : kNumericFlags)
    if (network || !f.network_only)
      options_[f.flag] = app.add_option(f.flag, values_[f.flag], f.help)->group("Model parameters");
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

core::Parameters ParameterFlags::resolve() const {
  core::Parameters p =
      preset_ == "deflation" ? core::Parameters::deflation() : core::Parameters::tweezers();
  auto given = [&](const char* flag) {
    const auto it = options_.find(flag);
    return it != options_.end() && it->second->count() > 0;
  };
  auto value = [&](const char* flag) { return values_.at(flag); };
  // p scales with L0 in the paper's sets (p = 0.1 L0 or 0.075 L0): a new L0 alone keeps p/L0.
  if (given("--L0")) {
    const double ratio = p.p_nm / p.L0_nm;
    p.L0_nm = value("--L0");
    p.p_nm = ratio * p.L0_nm;
  }
  if (given("--lmax-ratio")) p.lmax_ratio = value("--lmax-ratio");
  if (given("--p")) p.p_nm = value("--p");
  if (given("--q")) p.q = value("--q");
  if (given("--k-bend")) p.k_bend_kBT = value("--k-bend");
  if (given("--theta0")) p.theta0_deg = value("--theta0");
  if (given("--k-surface")) p.k_surface = value("--k-surface");
  if (given("--k-volume")) p.k_volume = value("--k-volume");
  if (given("--area")) p.area_desired_nm2 = value("--area");
  if (given("--volume")) p.volume_desired_nm3 = value("--volume");
  if (given("--scale-inplane")) p.scale_wlc = p.scale_plaquette = value("--scale-inplane");
  if (given("--scale-wlc")) p.scale_wlc = value("--scale-wlc");
  if (given("--scale-plaquette")) p.scale_plaquette = value("--scale-plaquette");
  if (given("--scale-bending")) p.scale_bending = value("--scale-bending");
  if (given("--scale-surface")) p.scale_surface = value("--scale-surface");
  if (given("--scale-volume")) p.scale_volume = value("--scale-volume");
  if (given("--bending"))
    p.bending = bending_ == "eq15" ? core::BendingModel::eq15 : core::BendingModel::eq4;
  if (given("--reference"))
    p.reference = reference_ == "per_link" ? core::Reference::per_link : core::Reference::global;
  p.validate();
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
                      {"reference", core::to_string(p.reference)},
                      {"scale",
                       {{"wlc", p.scale_wlc},
                        {"plaquette", p.scale_plaquette},
                        {"bending", p.scale_bending},
                        {"surface", p.scale_surface},
                        {"volume", p.scale_volume}}}};
  if (p.area_desired_nm2) j["area_desired_nm2"] = *p.area_desired_nm2;
  if (p.volume_desired_nm3) j["volume_desired_nm3"] = *p.volume_desired_nm3;
  return j;
}

}  // namespace erythro::studies
