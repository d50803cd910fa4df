#include "studies/report.hpp"

#include <cmath>
#include <cstdio>

#include "base/error.hpp"
#include "core/units.hpp"
#include "studies/parameter_settings.hpp"

namespace erythro::studies {

nlohmann::json energy_json(const core::EnergyTerms& e) {
  using core::Term;
  nlohmann::json j;
  for (Term t :
       {Term::wlc, Term::plaquette, Term::bending, Term::surface, Term::volume, Term::load})
    j[core::to_string(t)] = e[t];
  j["total"] = e.total();
  return j;
}

nlohmann::json counts_json(const mesh::Topology& t) {
  return {{"vertices", t.num_vertices()},
          {"links", t.num_links()},
          {"triangles", t.num_triangles()},
          {"hinges", t.num_hinges()}};
}

nlohmann::json degree_histogram_json(const mesh::Topology& t) {
  nlohmann::json j = nlohmann::json::object();
  const auto h = mesh::degree_histogram(t.degree());
  for (size_t d = 0; d < h.size(); ++d)
    if (h[d] > 0) j[std::to_string(d)] = h[d];
  return j;
}

ForceResidual force_residual(const mesh::Points& g) {
  double sum2 = 0, max2 = 0;
  for (Eigen::Index v = 0; v < g.cols(); ++v) {
    const double f2 = g.col(v).squaredNorm();
    sum2 += f2;
    max2 = std::max(max2, f2);
  }
  return {std::sqrt(sum2 / std::max<double>(1, g.cols())), std::sqrt(max2)};
}

nlohmann::json energy_report(const core::Energy& energy, const mesh::Points& x,
                             mesh::Points* gradient_out) {
  mesh::Points g;
  const core::EnergyTerms e = energy.evaluate(x, &g);
  if (!e.feasible) {
    const std::string why = core::describe_infeasibility(energy, x);
    if (!why.empty()) throw Error("the network is outside the energy's domain: " + why);
    // Every element is in range, so the parameters overflow the energy (e.g. an enormous L0).
    throw Error(
        "the energy is not finite although every link, plaquette and vertex is in "
        "range: check the parameters");
  }
  const auto& top = energy.topology();
  const ForceResidual r = force_residual(g);
  nlohmann::json j = {{"energy_pN_nm", energy_json(e)},
                      {"area_nm2", mesh::total_area(top, x)},
                      {"volume_nm3", mesh::enclosed_volume(top, x)},
                      {"area_desired_nm2", energy.area_desired()},
                      {"volume_desired_nm3", energy.volume_desired()},
                      {"counts", counts_json(top)},
                      {"degree_histogram", degree_histogram_json(top)},
                      {"force_rms_pN", r.rms_pN},
                      {"force_max_pN", r.max_pN},
                      {"parameters", to_json(energy.parameters())}};
  if (gradient_out) *gradient_out = std::move(g);
  return j;
}

namespace {
nlohmann::json pair_json(const core::ModulusPair& m) {
  return {{"measured", m.measured}, {"closed_form", m.closed_form}};
}
}  // namespace

nlohmann::json moduli_json(const core::Moduli& m) {
  return {{"mu_uN_per_m", pair_json(m.mu_uN_per_m)}, {"K_uN_per_m", pair_json(m.K_uN_per_m)},
          {"E_uN_per_m", pair_json(m.E_uN_per_m)},   {"nu", pair_json(m.nu)},
          {"kappa_J", pair_json(m.kappa_J)},         {"kappa_c_J", pair_json(m.kappa_c_J)},
          {"kappa_g_J", pair_json(m.kappa_g_J)}};
}

void print_moduli_table(std::ostream& os, const core::Moduli& m) {
  auto row = [&](const char* name, const char* unit, const core::ModulusPair& v) {
    char line[160];
    std::snprintf(line, sizeof line, "  %-8s %-6s %14.6g %14.6g   %9.2e\n", name, unit, v.measured,
                  v.closed_form, v.measured / v.closed_form - 1.0);
    os << line;
  };
  os << "  modulus  unit         measured    closed form   rel. diff\n";
  row("mu", "uN/m", m.mu_uN_per_m);
  row("K", "uN/m", m.K_uN_per_m);
  row("E", "uN/m", m.E_uN_per_m);
  row("nu", "", m.nu);
  row("kappa", "J", m.kappa_J);
  row("kappa_c", "J", m.kappa_c_J);
  row("kappa_g", "J", m.kappa_g_J);
}

}  // namespace erythro::studies
