#include "studies/parameter_settings.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "base/error.hpp"
#include "base/format.hpp"
#include "core/link_laws.hpp"
#include "core/link_table.hpp"
#include "studies/settings.hpp"

namespace erythro::studies {

namespace {
using Kind = ParameterKey::Kind;
using core::Parameters;

double number(const ParameterValue& v) {
  return std::get<double>(v);
}
const std::string& name(const ParameterValue& v) {
  return std::get<std::string>(v);
}

using detail::joined;
// A number, or an optional one (area, volume, FENE k), as the table shows it: empty when unset.
std::string optional_number(const std::optional<double>& v) {
  return v ? format_number(*v) : std::string();
}

// A member of Parameters as an entry's apply and show (captureless lambdas, so the table stays
// a constant of function pointers).
#define ERYTHRO_NUMBER(member)                                          \
  [](Parameters& p, const ParameterValue& v) { p.member = number(v); }, \
      [](const Parameters& p) { return optional_number(p.member); }

const std::vector<ParameterKey> kKeys = {
    {"preset",
     "",
     "paper parameter set: tweezers (Fig. 6) or deflation (Fig. 5)",
     "",
     Kind::name,
     false,
     {"tweezers", "deflation"},
     "",
     nullptr,
     [](const Parameters&) { return std::string(); }},
    // The paper's sets have p = 0.1 L0 and 0.075 L0: a new L0 alone keeps the preset's p/L0.
    {"L0",
     "L0",
     "equilibrium link length; also sets Lmax = lmax_ratio L0 and the L0 of Eqs. 2-3, and p keeps "
     "the preset's p/L0 unless p is given",
     "nm",
     Kind::number,
     false,
     {},
     "",
     [](Parameters& p, const ParameterValue& v) {
       const double ratio = p.p_nm / p.L0_nm;
       p.L0_nm = number(v);
       p.p_nm = ratio * p.L0_nm;
     },
     [](const Parameters& p) { return format_number(p.L0_nm); }},
    {"lmax_ratio",
     "Lmax/L0",
     "contour length of the link over L0",
     "",
     Kind::number,
     false,
     {},
     "",
     ERYTHRO_NUMBER(lmax_ratio)},
    {"p",
     "p",
     "persistence length of the WLC (Eq. 9)",
     "nm",
     Kind::number,
     false,
     {},
     "",
     ERYTHRO_NUMBER(p_nm)},
    {"q",
     "q",
     "exponent of the plaquette term C_q/A^q (Eq. 7)",
     "",
     Kind::number,
     false,
     {},
     "",
     ERYTHRO_NUMBER(q)},
    {"k_bend",
     "k_bend",
     "bending constant of Eq. 4 (k_bend = 2 sqrt(3) kappa)",
     "kBT",
     Kind::number,
     false,
     {},
     "",
     ERYTHRO_NUMBER(k_bend_kBT)},
    {"theta0",
     "theta_0",
     "spontaneous angle between adjacent plaquettes",
     "degrees",
     Kind::number,
     false,
     {},
     "",
     ERYTHRO_NUMBER(theta0_deg)},
    {"k_surface",
     "k_surface",
     "surface-constraint prefactor (Eq. 3)",
     "",
     Kind::number,
     true,
     {},
     "",
     ERYTHRO_NUMBER(k_surface)},
    {"k_volume",
     "k_volume",
     "volume-constraint prefactor (Eq. 2)",
     "",
     Kind::number,
     true,
     {},
     "",
     ERYTHRO_NUMBER(k_volume)},
    {"area",
     "A_total^desired",
     "desired total area",
     "nm^2",
     Kind::number,
     true,
     {},
     "the mesh's own",
     ERYTHRO_NUMBER(area_desired_nm2)},
    {"volume",
     "Omega_total^desired",
     "desired enclosed volume",
     "nm^3",
     Kind::number,
     true,
     {},
     "the mesh's own",
     ERYTHRO_NUMBER(volume_desired_nm3)},
    // Before the two scales it sets, so that either given alone overrides its own term.
    {"scale_inplane",
     "",
     "sets scale_wlc and scale_plaquette together",
     "",
     Kind::number,
     false,
     {},
     "",
     [](Parameters& p, const ParameterValue& v) { p.scale_wlc = p.scale_plaquette = number(v); },
     [](const Parameters& p) { return format_number(p.scale_wlc); }},
    {"scale_wlc",
     "",
     "factor on the WLC link term (0: off)",
     "",
     Kind::number,
     false,
     {},
     "",
     ERYTHRO_NUMBER(scale_wlc)},
    {"scale_plaquette",
     "",
     "factor on the plaquette term (0: off)",
     "",
     Kind::number,
     false,
     {},
     "",
     ERYTHRO_NUMBER(scale_plaquette)},
    {"scale_bending",
     "",
     "factor on the bending term (0: off)",
     "",
     Kind::number,
     false,
     {},
     "",
     ERYTHRO_NUMBER(scale_bending)},
    {"scale_surface",
     "",
     "factor on the surface constraint (0: off)",
     "",
     Kind::number,
     true,
     {},
     "",
     ERYTHRO_NUMBER(scale_surface)},
    {"scale_volume",
     "",
     "factor on the volume constraint (0: off)",
     "",
     Kind::number,
     true,
     {},
     "",
     ERYTHRO_NUMBER(scale_volume)},
    {"link_law",
     "",
     "spectrin link law: wlc (Eqs. 8-9), fene, wlc_hardening or tabulated (docs/model.md, \"Link "
     "laws\")",
     "",
     Kind::name,
     false,
     {"wlc", "fene", "wlc_hardening", "tabulated"},
     "",
     [](Parameters& p, const ParameterValue& v) {
       p.link_law = *core::link_law_from_string(name(v));
     },
     [](const Parameters& p) { return std::string(core::to_string(p.link_law)); }},
    {"fene_k",
     "k",
     "fene: spring constant",
     "pN/nm",
     Kind::number,
     false,
     {},
     "matched to the WLC's mu",
     ERYTHRO_NUMBER(fene_k_pN_per_nm)},
    {"hardening_onset",
     "L_h/L0",
     "wlc_hardening: where the stiffening starts",
     "",
     Kind::number,
     false,
     {},
     "",
     ERYTHRO_NUMBER(hardening_onset_ratio)},
    {"hardening_beta",
     "beta",
     "wlc_hardening: stiffening strength, in units of kBT/p",
     "",
     Kind::number,
     false,
     {},
     "",
     ERYTHRO_NUMBER(hardening_beta)},
    {"hardening_exponent",
     "n",
     "wlc_hardening: exponent, integer 3 to 12",
     "",
     Kind::integer,
     false,
     {},
     "",
     [](Parameters& p, const ParameterValue& v) {
       p.hardening_exponent = static_cast<int>(number(v));
     },
     [](const Parameters& p) { return format_number(p.hardening_exponent); }},
    {"link_table",
     "",
     "tabulated: force-extension CSV (columns extension_nm, force_pN)",
     "",
     Kind::file,
     false,
     {},
     "",
     [](Parameters& p, const ParameterValue& v) {
       p.link_table = core::read_link_table_csv(name(v));
     },
     [](const Parameters&) { return std::string(); }},
    {"bending",
     "",
     "bending energy: eq4 (plain hinge sum) or eq15 (hinges weighted by A_alpha A_beta / "
     "<A_alpha A_beta>)",
     "",
     Kind::name,
     true,
     {"eq4", "eq15"},
     "",
     [](Parameters& p, const ParameterValue& v) {
       p.bending = name(v) == "eq15" ? core::BendingModel::eq15 : core::BendingModel::eq4;
     },
     [](const Parameters& p) { return std::string(core::to_string(p.bending)); }},
    {"reference",
     "",
     "in-plane reference: global (one L0) or per_link (each link's own length in the reference "
     "geometry: the input mesh, or --reference-mesh)",
     "",
     Kind::name,
     true,
     {"global", "per_link"},
     "",
     [](Parameters& p, const ParameterValue& v) {
       p.reference = name(v) == "per_link" ? core::Reference::per_link : core::Reference::global;
     },
     [](const Parameters& p) { return std::string(core::to_string(p.reference)); }},
};
#undef ERYTHRO_NUMBER

// The value of one key: given, else the scene's. The scene is read even where a given value
// overrides it, so that its key counts as known (Scene reports unknown keys).
std::optional<ParameterValue> lookup(const ParameterKey& k, const Scene& scene,
                                     const ParameterOverrides& given) {
  const std::string skey = std::string("parameters.") + k.key;
  std::optional<ParameterValue> from_scene;
  if (k.kind == Kind::file) {
    if (auto f = scene.file(skey)) from_scene = *f;
  } else if (k.kind == Kind::name) {
    if (auto s = scene.string(skey)) from_scene = *s;
  } else if (auto v = scene.number(skey)) {
    from_scene = *v;
  }
  const auto it = given.find(k.key);
  return it != given.end() ? std::optional<ParameterValue>(it->second) : from_scene;
}

// A value of the right kind, and a name among the key's choices.
void check_value(const ParameterKey& k, const ParameterValue& v, const std::string& where) {
  const bool text = k.kind == Kind::name || k.kind == Kind::file;
  if (text != std::holds_alternative<std::string>(v))
    throw Error(where + "parameter " + k.key + " must be " + (text ? "a name" : "a number"));
  if (k.kind == Kind::integer && number(v) != std::round(number(v)))
    throw Error(where + "parameter " + k.key + " must be an integer, not " +
                format_number(number(v)));
  if (k.kind == Kind::name &&
      std::find(k.choices.begin(), k.choices.end(), name(v)) == k.choices.end())
    throw Error(where + "parameters." + k.key + " must be " + joined(k.choices, " or ") +
                ", not \"" + name(v) + "\"");
}

// validate()'s error for a scene value, named at the scene's line. validate() names a parameter
// as "parameter NAME = ...", NAME the key (scale_inplane is validated as scale_wlc).
[[noreturn]] void rethrow_at_scene_line(const Error& e, const Scene& scene,
                                        const ParameterOverrides& given) {
  const std::string what = e.what();
  if (scene.empty()) throw e;
  for (const ParameterKey& k : kKeys) {
    if (given.count(k.key)) continue;
    const std::string name = std::string(k.key) == "scale_inplane" ? "scale_wlc" : k.key;
    const std::string at = scene.where(std::string("parameters.") + k.key);
    if (at != scene.path() && what.rfind("parameter " + name + " = ", 0) == 0)
      throw Error(at + ": " + what);
  }
  throw Error(what + " (given values and " + scene.path() + ")");
}
}  // namespace

std::string ParameterKey::flag() const {
  std::string f = std::string("--") + key;
  for (char& c : f)
    if (c == '_') c = '-';
  return f;
}

std::string ParameterKey::help() const {
  std::string h = meaning;
  if (*unit) h += std::string(" (") + unit + ")";
  if (std::string(key) == "preset") return h + " [tweezers]";
  const std::string t = show(Parameters::tweezers()), d = show(Parameters::deflation());
  if (t.empty() && d.empty()) return *unset ? h + " [" + unset + "]" : h;
  return h + " [" + (t == d ? t : t + " tweezers, " + d + " deflation") + "]";
}

const std::vector<ParameterKey>& parameter_keys() {
  return kKeys;
}

const ParameterKey& parameter_key(const std::string& key) {
  for (const ParameterKey& k : kKeys)
    if (key == k.key) return k;
  std::vector<std::string> names;
  for (const ParameterKey& k : kKeys) names.push_back(k.key);
  throw Error("unknown parameter '" + key + "' (known: " + joined(names, ", ") + ")");
}

core::Parameters preset(const std::string& name) {
  if (name == "tweezers") return Parameters::tweezers();
  if (name == "deflation") return Parameters::deflation();
  throw Error("parameter preset must be tweezers or deflation, not \"" + name + "\"");
}

core::Parameters resolve_parameters(const Scene& scene, const ParameterOverrides& given,
                                    const std::string& default_preset, bool network) {
  for (const auto& [key, value] : given) {
    const ParameterKey& k = parameter_key(key);
    if (k.network_only && !network)
      throw Error("parameter " + key + " does not enter this study (it needs a closed network)");
    check_value(k, value, "");
  }
  auto where = [&](const ParameterKey& k) {
    return given.count(k.key) ? std::string()
                              : scene.where(std::string("parameters.") + k.key) + ": ";
  };
  const ParameterKey& preset_key = kKeys.front();
  const std::optional<ParameterValue> chosen = lookup(preset_key, scene, given);
  if (chosen) check_value(preset_key, *chosen, where(preset_key));
  Parameters p = preset(chosen ? name(*chosen) : default_preset);
  for (const ParameterKey& k : kKeys) {
    if (!k.apply || (k.network_only && !network)) continue;
    const std::optional<ParameterValue> v = lookup(k, scene, given);
    if (!v) continue;
    check_value(k, *v, where(k));
    k.apply(p, *v);
  }
  if (p.link_law == core::LinkLaw::tabulated && !p.link_table)
    throw Error("link law tabulated needs a force-extension table (link_table, --link-table FILE)");
  try {
    p.validate();
  } catch (const Error& e) {
    rethrow_at_scene_line(e, scene, given);
  }
  return p;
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

std::string parameter_table_markdown() {
  std::ostringstream os;
  os << "| flag | scene key | paper symbol | meaning | unit | `tweezers` (default) | `deflation` "
        "|\n"
     << "|---|---|---|---|---|---|---|\n";
  for (const ParameterKey& k : kKeys) {
    std::string t = k.show(Parameters::tweezers()), d = k.show(Parameters::deflation());
    if (t.empty()) t = k.unset;
    if (d.empty()) d = k.unset;
    os << "| `" << k.flag() << "` | `" << k.key << "` | " << k.symbol << " | " << k.meaning
       << (k.network_only ? "; closed networks only" : "") << " | " << (*k.unit ? k.unit : "-")
       << " | " << t << " | " << d << " |\n";
  }
  return os.str();
}

}  // namespace erythro::studies
