#include "studies/fig4.hpp"

#include <filesystem>
#include <iostream>

#include "base/atomic_file.hpp"
#include "base/error.hpp"
#include "core/moduli.hpp"
#include "mesh/generators.hpp"
#include "mesh/io.hpp"
#include "studies/interrupt.hpp"
#include "studies/network.hpp"

namespace erythro::studies {

const std::vector<Setting<Fig4Settings>>& fig4_settings() {
  using S = Fig4Settings;
  ERYTHRO_SETTINGS_TABLE(
      static const std::vector<Setting<S>> table = {
          {.key = "level",
           .flag = "--level",
           .member = &S::level,
           .unit = "",
           .help = "icosahedron level of the network before decimation (6: 40,962 vertices)",
           .lo = 2,
           .hi = 8},
          {.key = "vertices",
           .flag = "--vertices",
           .member = &S::vertices,
           .unit = "",
           .help = "vertices kept after random decimation (the paper's 28,673)",
           .lo = 1},
          {.key = "seed",
           .flag = "--seed",
           .member = &S::seed,
           .unit = "",
           .help = "decimation seed"},
          {.key = "mesh",
           .flag = "--mesh",
           .member = &S::mesh,
           .unit = "",
           .help = "a network on the biconcave surface instead, e.g. out/fig3a/network.ply from "
                   "erythro generate (the paper's Fig. 4 a)",
           .is_file = true},
          {.key = "solver",
           .flag = "--solver",
           .member = &S::solver,
           .unit = "",
           .help = "the minimizer of both relaxations",
           .choices = solver_names()},
      };)
  return table;
}

namespace {
struct Fidelity {
  double max_nm = 0, mean_nm = 0;
  std::vector<double> per_vertex;
};

Fidelity distance_to(const mesh::Eq14Surface& surface, const mesh::Points& x) {
  Fidelity f;
  const int n = static_cast<int>(x.cols());
  f.per_vertex.resize(n);
#pragma omp parallel for schedule(static)
  for (int v = 0; v < n; ++v) f.per_vertex[v] = surface.distance(x.col(v));
  for (double d : f.per_vertex) f.max_nm = std::max(f.max_nm, d), f.mean_nm += d / n;
  return f;
}

nlohmann::json shape_json(const mesh::Eq14Surface& surface, const mesh::Topology& topology,
                          const mesh::Points& x) {
  const ShapeMetrics m = shape_metrics(topology, x);
  const Fidelity f = distance_to(surface, x);
  return {{"distance_max_nm", f.max_nm},
          {"distance_mean_nm", f.mean_nm},
          {"diameter_um", m.diameter_um},
          {"thickness_um", m.thickness_um},
          {"center_thickness_um", m.center_thickness_um}};
}

// The analytic shape's numbers; its largest thickness is the maximum of the half-thickness
// over r.
nlohmann::json analytic_json(const mesh::Eq14Surface& s) {
  double hmax = 0;
  for (int i = 0; i <= 20000; ++i) hmax = std::max(hmax, s.half_thickness(s.R * i / 20000.0));
  return {{"diameter_um", 2 * s.R * 1e-3},
          {"thickness_um", 2 * hmax * 1e-3},
          {"center_thickness_um", 2 * s.half_thickness(0) * 1e-3},
          {"area_um2", s.area() * 1e-6},
          {"volume_um3", s.volume() * 1e-9}};
}

// One bending model's relaxation from the start: its summary with the shape's distance to
// Eq. 14 and its triangles' shear; writes the relaxed mesh. Returns the relaxed positions.
mesh::Points relax_model(const Fig4Study& study, const core::Parameters& base,
                         core::BendingModel model, const mesh::Surface& start, double mu,
                         const std::string& out, bool quiet, nlohmann::json& j) {
  const mesh::Eq14Surface biconcave = mesh::Eq14Surface::biconcave();
  core::Parameters p = base;
  p.bending = model;
  const core::Energy energy(start.topology, p, start.x);
  mesh::Points x = start.x;
  RelaxSettings settings;
  settings.solver = solver_from_string(study.settings.solver);
  study.stopping.apply_to(settings);
  settings.stop = interrupted;  // SIGINT where a caller catches it (the Python module)
  if (!quiet) settings.log = &std::cerr;
  if (!quiet) std::cerr << "fig4: relaxing with " << core::to_string(model) << " bending\n";
  const minimizers::Report r = relax(energy, x, settings);
  nlohmann::json c = relax_summary(energy, x, r);
  c.update(shape_json(biconcave, start.topology, x));
  c["triangle_shear_energy_pN_nm"] = triangle_shear_energy(start.topology, x, mu);
  j[core::to_string(model)] = c;
  const mesh::Surface relaxed{start.topology, x};
  const std::string stem = out + "/fig4_" + core::to_string(model);
  mesh::write_ply(stem + ".ply", relaxed);
  mesh::write_vtp(stem + ".vtp", relaxed,
                  {{"distance_to_eq14_nm", 1, distance_to(biconcave, x).per_vertex}});
  if (!minimizers::converged(r))
    throw Error("fig4: the " + std::string(core::to_string(model)) +
                " relaxation did not converge: " + r.message);
  return x;
}
}  // namespace

nlohmann::json run_fig4(const Fig4Study& study, const std::string& out, bool quiet) {
  const Fig4Settings& s = study.settings;
  check_settings(fig4_settings(), s, "fig4.");
  const mesh::Eq14Surface biconcave = mesh::Eq14Surface::biconcave();
  // The start: the icosahedron network mapped onto Eq. 14 by equal areas, or a given network
  // (a liquefied one from erythro generate lies on the surface already).
  mesh::Surface start;
  double L0 = 0;
  if (s.mesh.empty()) {
    const mesh::Surface sphere = sphere_network(s.level, s.vertices, s.seed);
    start = mesh::map_equal_area(sphere, biconcave);
    L0 = mean_link_length(sphere);
  } else {
    start = read_scaled(s.mesh, study.units);
    L0 = mean_link_length(start);
  }
  // A network of another link length than the parameters' L0 is coarse-grained to it with the
  // same moduli (needs_coarse_graining, Parameters::coarse_grained).
  core::Parameters base = study.parameters;
  const bool coarse = needs_coarse_graining(L0, base.L0_nm);
  if (coarse) base = base.coarse_grained(L0);
  if (!study.reference_chosen) base.reference = core::Reference::per_link;
  if (!s.mesh.empty()) check_scale(s.mesh, start.topology, start.x, base, coarse, study.units);
  std::filesystem::create_directories(out);
  nlohmann::json j;
  j["network"] = {{"vertices", start.topology.num_vertices()},
                  {"mean_link_nm", L0},
                  {"coarse_grained", coarse},
                  {"L0_nm", base.L0_nm},
                  {"reference", core::to_string(base.reference)}};
  if (s.mesh.empty()) {
    j["network"].update({{"source", "icosahedron"}, {"level", s.level}, {"seed", s.seed}});
  } else {
    j["network"]["source"] = s.mesh;
    j["network"].update(study.units.to_json());
  }
  // Shear stored in the network's triangles (studies/network.hpp), with the Eq. 1 shear
  // modulus: the paper's measure of how far a network is from shear-free.
  const double mu = core::homogenized_moduli(base).mu_uN_per_m.closed_form / 1000.0;
  j["analytic"] = analytic_json(biconcave);
  j["start"] = shape_json(biconcave, start.topology, start.x);
  j["start"]["triangle_shear_energy_pN_nm"] = triangle_shear_energy(start.topology, start.x, mu);
  const mesh::Points a =
      relax_model(study, base, core::BendingModel::eq4, start, mu, out, quiet, j);
  const mesh::Points b =
      relax_model(study, base, core::BendingModel::eq15, start, mu, out, quiet, j);
  j["eq4_vs_eq15"] = {{"max_vertex_distance_nm", (a - b).colwise().norm().maxCoeff()},
                      {"mean_vertex_distance_nm", (a - b).colwise().norm().mean()}};
  write_atomically(out + "/fig4.json", [&](std::ostream& os) { os << j.dump(2) << '\n'; });
  return j;
}

}  // namespace erythro::studies
