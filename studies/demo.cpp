#include "studies/demo.hpp"

#include <chrono>
#include <filesystem>

#include "base/atomic_file.hpp"
#include "base/error.hpp"
#include "core/energy.hpp"
#include "mesh/io.hpp"
#include "studies/network.hpp"
#include "studies/report.hpp"

namespace erythro::studies {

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

DemoResult run_demo(const DemoStudy& study, const std::string& out) {
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw Error("cannot create the output folder " + out + ": " + ec.message());
  const auto t0 = std::chrono::steady_clock::now();
  const mesh::Surface sphere = paper_network(study.seed);
  DemoResult r;
  r.report = {{"network",
               {{"generator", "icosphere level 6, 12289 deleted"},
                {"seed", study.seed},
                {"counts", counts_json(sphere.topology)},
                {"degree_histogram", degree_histogram_json(sphere.topology)},
                {"generate_s", seconds_since(t0)}}}};
  // The network is its own reference (desired area and volume: the sphere's). Eq. 4 and the
  // Eq. 15 variant side by side; forces show where the unrelaxed network wants to move.
  mesh::Points gradient;
  for (auto bending : {core::BendingModel::eq4, core::BendingModel::eq15}) {
    core::Parameters p = study.parameters;
    p.bending = bending;
    const core::Energy energy(sphere.topology, p, sphere.x);
    mesh::Points g;
    nlohmann::json j = energy_report(energy, sphere.x, &g);
    j["energy_gradient_ms"] = 1e3 * time_evaluation(energy, sphere.x, 20);
    r.report[std::string("energy_") + core::to_string(bending)] = j;
    if (bending == study.parameters.bending) gradient = g;
  }
  write_network(out + "/network", sphere, gradient);
  r.moduli = core::homogenized_moduli(study.parameters);
  r.report["moduli"] = moduli_json(r.moduli);
  write_atomically(out + "/demo.json", [&](std::ostream& os) { os << r.report.dump(2) << '\n'; });
  return r;
}

}  // namespace erythro::studies
