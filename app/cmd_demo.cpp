// erythro demo: the paper's network, its energy by term and the homogenized moduli.
// (The main job, scripts/demo.sh, is the optical-tweezers study: erythro stretch.)
#include <chrono>
#include <filesystem>
#include <iostream>

#include "app/cli_params.hpp"
#include "app/commands.hpp"
#include "base/atomic_file.hpp"
#include "base/error.hpp"
#include "core/energy.hpp"
#include "core/moduli.hpp"
#include "mesh/generators.hpp"
#include "mesh/io.hpp"
#include "studies/network.hpp"
#include "studies/report.hpp"

namespace erythro::app {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Mean wall time of one energy+gradient evaluation (s).
double time_evaluation(const core::Energy& e, const mesh::Points& x, int repeats) {
  mesh::Points g;
  e.evaluate(x, &g);  // warm-up: scratch allocation
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < repeats; ++i) e.evaluate(x, &g);
  return seconds_since(t0) / repeats;
}

// The network and, for ParaView, the force on each junction (-dF/dx).
void write_network(const std::string& stem, const mesh::Surface& s, const mesh::Points& gradient) {
  mesh::write_ply(stem + ".ply", s);
  const mesh::Points force = -gradient;
  mesh::write_vtp(stem + ".vtp", s, {{"force_pN", 3, {force.data(), force.data() + force.size()}}});
}

}  // namespace

Action add_demo_command(CLI::App& app) {
  struct Options {
    std::string out = "out/demo";
    uint64_t seed = 1;
    ParameterFlags flags;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "demo",
      "Generate the paper's 28,673-vertex network on the sphere, report its energy by "
      "term (Eq. 4 and Eq. 15 bending) and the moduli of the parameter set");
  cmd->add_option("--out", o->out, "output folder [out/demo]");
  cmd->add_option("--seed", o->seed, "seed of the random decimation [1]");
  o->flags.add_to(*cmd);
  return [o] {
    const core::Parameters params = o->flags.resolve();
    std::error_code ec;
    std::filesystem::create_directories(o->out, ec);
    if (ec) throw Error("cannot create the output folder " + o->out + ": " + ec.message());
    auto t0 = std::chrono::steady_clock::now();
    std::cout << "[1/4] network: level-6 icosahedron (40,962 vertices) on the Eq. 14 sphere, "
                 "12,289 deleted at random (seed "
              << o->seed << "), retriangulated (Delaunay, CGAL)\n";
    const mesh::Surface sphere = paper_network(o->seed);
    const double t_generate = seconds_since(t0);
    std::cout << "      " << sphere.topology.num_vertices() << " vertices, "
              << sphere.topology.num_links() << " links, " << sphere.topology.num_triangles()
              << " plaquettes in " << t_generate << " s\n";

    std::cout << "[2/4] energy of Eq. 1 (parameters: p = " << params.p_nm
              << " nm, k_bend = " << params.k_bend_kBT << " kBT, theta0 = " << params.theta0_deg
              << " deg)\n";
    nlohmann::json report = {{"network",
                              {{"generator", "icosphere level 6, 12289 deleted"},
                               {"seed", o->seed},
                               {"counts", counts_json(sphere.topology)},
                               {"degree_histogram", degree_histogram_json(sphere.topology)},
                               {"generate_s", t_generate}}}};
    // The network is its own reference (desired area and volume: the sphere's). Eq. 4 and the
    // Eq. 15 variant side by side; forces show where the unrelaxed network wants to move.
    mesh::Points gradient;
    for (auto bending : {core::BendingModel::eq4, core::BendingModel::eq15}) {
      core::Parameters p = params;
      p.bending = bending;
      const core::Energy energy(sphere.topology, p, sphere.x);
      mesh::Points g;
      nlohmann::json j = energy_report(energy, sphere.x, &g);
      const double t_eval = time_evaluation(energy, sphere.x, 20);
      j["energy_gradient_ms"] = 1e3 * t_eval;
      const auto& E = j["energy_pN_nm"];
      std::cout << "      bending " << core::to_string(bending) << ": total "
                << E["total"].get<double>() << " pN nm (wlc " << E["wlc"].get<double>()
                << ", plaquette " << E["plaquette"].get<double>() << ", bending "
                << E["bending"].get<double>() << ", surface " << E["surface"].get<double>()
                << ", volume " << E["volume"].get<double>() << "); rms force "
                << j["force_rms_pN"].get<double>() << " pN; energy+gradient " << 1e3 * t_eval
                << " ms\n";
      report[std::string("energy_") + core::to_string(bending)] = j;
      if (bending == params.bending) gradient = g;
    }
    std::cout << "      area " << mesh::total_area(sphere.topology, sphere.x) * 1e-6
              << " um^2, volume " << mesh::enclosed_volume(sphere.topology, sphere.x) * 1e-9
              << " um^3 (Eq. 14 sphere: 134.4 um^2, 146.5 um^3)\n";
    write_network(o->out + "/network", sphere, gradient);

    std::cout << "[3/4] homogenized moduli (flat periodic patch, from the same kernels):\n";
    const core::Moduli m = core::homogenized_moduli(params);
    print_moduli_table(std::cout, m);
    report["moduli"] = moduli_json(m);

    const std::string json_path = o->out + "/demo.json";
    write_atomically(json_path, [&](std::ostream& os) { os << report.dump(2) << '\n'; });
    std::cout << "[4/4] wrote " << json_path << ", " << o->out << "/network.ply and " << o->out
              << "/network.vtp (ParaView: degree, force; with --bending eq15, the Eq. 15 force)\n";
    return 0;
  };
}

}  // namespace erythro::app
