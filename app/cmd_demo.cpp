// erythro demo: the paper's network, its energy by term and the homogenized moduli
// (studies::run_demo). (The main job, scripts/demo.sh, is the optical-tweezers study: erythro
// stretch.)
#include <iostream>

#include "app/cli_params.hpp"
#include "app/commands.hpp"
#include "studies/demo.hpp"
#include "studies/report.hpp"

namespace erythro::app {

namespace {
// One line per bending model: the energy by term, the force residual and the evaluation time.
void print_energy(const char* bending, const nlohmann::json& j) {
  const auto& E = j["energy_pN_nm"];
  std::cout << "      bending " << bending << ": total " << E["total"].get<double>()
            << " pN nm (wlc " << E["wlc"].get<double>() << ", plaquette "
            << E["plaquette"].get<double>() << ", bending " << E["bending"].get<double>()
            << ", surface " << E["surface"].get<double>() << ", volume "
            << E["volume"].get<double>() << "); rms force " << j["force_rms_pN"].get<double>()
            << " pN; energy+gradient " << j["energy_gradient_ms"].get<double>() << " ms\n";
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
    DemoStudy study{o->seed, o->flags.resolve()};
    const core::Parameters& params = study.parameters;
    const DemoResult r = run_demo(study, o->out);
    std::cout << "[1/4] network: level-6 icosahedron (40,962 vertices) on the Eq. 14 sphere, "
                 "12,289 deleted at random (seed "
              << o->seed << "), retriangulated (Delaunay, CGAL)"
              << "\n";
    const nlohmann::json& net = r.report["network"];
    const nlohmann::json& eq4 = r.report["energy_eq4"];
    std::cout << "      " << net["counts"]["vertices"] << " vertices, " << net["counts"]["links"]
              << " links, " << net["counts"]["triangles"] << " plaquettes in "
              << net["generate_s"].get<double>() << " s\n";
    std::cout << "[2/4] energy of Eq. 1 (parameters: p = " << params.p_nm
              << " nm, k_bend = " << params.k_bend_kBT << " kBT, theta0 = " << params.theta0_deg
              << " deg)\n";
    print_energy("eq4", eq4);
    print_energy("eq15", r.report["energy_eq15"]);
    std::cout << "      area " << eq4["area_nm2"].get<double>() * 1e-6 << " um^2, volume "
              << eq4["volume_nm3"].get<double>() * 1e-9
              << " um^3 (Eq. 14 sphere: 134.4 um^2, 146.5 um^3)\n";
    std::cout << "[3/4] homogenized moduli (flat periodic patch, from the same kernels):\n";
    print_moduli_table(std::cout, r.moduli);
    std::cout << "[4/4] wrote " << o->out << "/demo.json, " << o->out << "/network.ply and "
              << o->out
              << "/network.vtp (ParaView: degree, force; with --bending eq15, the Eq. 15 force)\n";
    return 0;
  };
}

}  // namespace erythro::app
