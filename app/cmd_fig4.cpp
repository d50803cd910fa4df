// erythro fig4 --out DIR: the paper's Fig. 4 test. A network on the analytic biconcave surface
// (Eq. 14), relaxed free-standing under Eq. 1 with the tweezers parameter set, should stay close
// to that surface; the paper finds Eq. 4 and Eq. 15 bending differ very slightly.
#include <filesystem>
#include <iostream>

#include "app/cli_params.hpp"
#include "app/commands.hpp"
#include "core/energy.hpp"
#include "core/moduli.hpp"
#include "mesh/atomic_file.hpp"
#include "mesh/error.hpp"
#include "mesh/generators.hpp"
#include "mesh/io.hpp"
#include "studies/network.hpp"
#include "studies/relax.hpp"

namespace erythro::app {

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

}  // namespace

Action add_fig4_command(CLI::App& app) {
  struct Options {
    std::string out, mesh;
    int level = 6, vertices = 28673;
    uint64_t seed = 1;
    std::string solver = "newton";
    bool quiet = false;
    ParameterFlags flags;
    MeshUnitFlags units;
    StoppingFlags stopping;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "fig4",
      "Paper Fig. 4: a network on the analytic biconcave surface, relaxed with Eq. 4 and "
      "with Eq. 15 bending; writes DIR/fig4.json and the relaxed meshes");
  cmd->add_option("--out", o->out, "output directory")->required();
  cmd->add_option("--level", o->level,
                  "icosahedron level of the network before decimation [6: 40,962 vertices]")
      ->check(CLI::Range(2, 8));
  cmd->add_option("--vertices", o->vertices,
                  "vertices kept after random decimation [28673, the paper's]")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", o->seed, "decimation seed [1]");
  cmd->add_option("--mesh", o->mesh,
                  "a network on the biconcave surface instead, e.g. out/fig3a/network.ply from "
                  "erythro generate (the paper's Fig. 4 a)")
      ->check(CLI::ExistingFile);
  o->units.add_to(*cmd);
  o->stopping.add_to(*cmd);
  cmd->add_option("--solver", o->solver, "newton, lbfgs, fire or cgmd [newton]")
      ->check(CLI::IsMember(solver_names()));
  cmd->add_flag("--quiet", o->quiet, "no progress lines on stderr");
  o->flags.add_to(*cmd);
  return [o] {
    const mesh::Eq14Surface biconcave = mesh::Eq14Surface::biconcave();
    // The start: the icosahedron network mapped onto Eq. 14 by equal areas, or a given network
    // (a liquefied one from erythro generate lies on the surface already).
    mesh::Surface start;
    double L0 = 0;
    const MeshUnits units = o->units.apply({}, !o->mesh.empty());
    if (o->mesh.empty()) {
      const mesh::Surface sphere = sphere_network(o->level, o->vertices, o->seed);
      start = mesh::map_equal_area(sphere, biconcave);
      L0 = mean_link_length(sphere);
    } else {
      start = read_scaled(o->mesh, units);
      L0 = mean_link_length(start);
    }
    // The paper's L0 = 75 nm suits its 28,673-vertex network (mean link 1.024 L0); a network of
    // another link length is coarse-grained to it with the same moduli (needs_coarse_graining,
    // Parameters::coarse_grained), whatever its number of vertices.
    core::Parameters base = o->flags.resolve();
    const int n = start.topology.num_vertices();
    const bool coarse = needs_coarse_graining(L0, base.L0_nm);
    if (coarse) base = base.coarse_grained(L0);
    // Default: every link stress-free at its length on the biconcave surface, as the paper's
    // network liquefied on that surface is (--reference global: one L0, stressed at the rim).
    if (!o->flags.given("--reference")) base.reference = core::Reference::per_link;
    if (!o->mesh.empty()) check_scale(o->mesh, start.topology, start.x, base, coarse, units);
    std::filesystem::create_directories(o->out);
    nlohmann::json j;
    j["network"] = {{"vertices", n},
                    {"mean_link_nm", L0},
                    {"coarse_grained", coarse},
                    {"L0_nm", base.L0_nm},
                    {"reference", core::to_string(base.reference)}};
    if (o->mesh.empty()) {
      j["network"].update({{"source", "icosahedron"}, {"level", o->level}, {"seed", o->seed}});
    } else {
      j["network"]["source"] = o->mesh;
      j["network"].update(units.to_json());
    }
    // Shear stored in the network's triangles (studies/network.hpp), with the Eq. 1 shear
    // modulus: the paper's measure of how far a network is from shear-free.
    const double mu = core::homogenized_moduli(base).mu_uN_per_m.closed_form / 1000.0;
    j["analytic"] = {{"diameter_um", 2 * biconcave.R * 1e-3},
                     {"thickness_um", 0.0},
                     {"center_thickness_um", 2 * biconcave.half_thickness(0) * 1e-3},
                     {"area_um2", biconcave.area() * 1e-6},
                     {"volume_um3", biconcave.volume() * 1e-9}};
    // Largest thickness of the analytic shape: maximum of the half-thickness over r.
    double hmax = 0;
    for (int i = 0; i <= 20000; ++i)
      hmax = std::max(hmax, biconcave.half_thickness(biconcave.R * i / 20000.0));
    j["analytic"]["thickness_um"] = 2 * hmax * 1e-3;
    j["start"] = shape_json(biconcave, start.topology, start.x);
    j["start"]["triangle_shear_energy_pN_nm"] = triangle_shear_energy(start.topology, start.x, mu);
    std::vector<mesh::Points> relaxed;
    for (const core::BendingModel model : {core::BendingModel::eq4, core::BendingModel::eq15}) {
      core::Parameters p = base;
      p.bending = model;
      const core::Energy energy(start.topology, p, start.x);
      mesh::Points x = start.x;
      RelaxSettings settings;
      settings.solver = solver_from_string(o->solver);
      o->stopping.resolve(Scene(), "").apply_to(settings);
      if (!o->quiet) settings.log = &std::cerr;
      if (!o->quiet) std::cerr << "fig4: relaxing with " << core::to_string(model) << " bending\n";
      const minimizers::Report r = relax(energy, x, settings);
      nlohmann::json c = relax_summary(energy, x, r);
      const nlohmann::json shape = shape_json(biconcave, start.topology, x);
      for (auto& [k, v] : shape.items()) c[k] = v;
      c["triangle_shear_energy_pN_nm"] = triangle_shear_energy(start.topology, x, mu);
      j[core::to_string(model)] = c;
      const Fidelity f = distance_to(biconcave, x);
      mesh::Surface out{start.topology, x};
      const std::string stem = o->out + "/fig4_" + core::to_string(model);
      mesh::write_ply(stem + ".ply", out);
      mesh::write_vtp(stem + ".vtp", out, {{"distance_to_eq14_nm", 1, f.per_vertex}});
      relaxed.push_back(x);
      if (!minimizers::converged(r))
        throw Error("fig4: the " + std::string(core::to_string(model)) +
                    " relaxation did not converge: " + r.message);
    }
    const double dmax = (relaxed[0] - relaxed[1]).colwise().norm().maxCoeff();
    const double dmean = (relaxed[0] - relaxed[1]).colwise().norm().mean();
    j["eq4_vs_eq15"] = {{"max_vertex_distance_nm", dmax}, {"mean_vertex_distance_nm", dmean}};
    const std::string text = j.dump(2);
    write_atomically(o->out + "/fig4.json", [&](std::ostream& os) { os << text << '\n'; });
    auto line = [&](const char* what, const nlohmann::json& c) {
      std::printf(
          "%-10s distance to Eq. 14: max %7.2f nm, mean %6.2f nm; diameter %.3f um, "
          "thickness %.3f um, centre %.3f um",
          what, c.value("distance_max_nm", 0.0), c.value("distance_mean_nm", 0.0),
          c["diameter_um"].get<double>(), c["thickness_um"].get<double>(),
          c["center_thickness_um"].get<double>());
      if (c.contains("triangle_shear_energy_pN_nm"))
        std::printf("; triangle shear %.4g pN nm", c["triangle_shear_energy_pN_nm"].get<double>());
      std::printf("\n");
    };
    line("analytic", j["analytic"]);
    line("start", j["start"]);
    line("eq4", j["eq4"]);
    line("eq15", j["eq15"]);
    std::printf("eq4 vs eq15: max vertex distance %.3f nm, mean %.3f nm\nwrote %s/fig4.json\n",
                dmax, dmean, o->out.c_str());
    return 0;
  };
}

}  // namespace erythro::app
