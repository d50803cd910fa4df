// Run time against error for the tweezers study (docs/performance.md, "Run time against error").
//
// Each run is a full `erythro stretch` ramp, F = 0 to 200 pN, on the Eq. 14 biconcave cell: the
// network, its coarse-grained parameters, the F = 0 relaxation and the load steps, timed from
// the start network to the last step. Its error is measured against the reference, the finest
// network (the level-6 icosahedron network, 40,962 vertices) with Newton to 1e-8 pN RMS, at
// 50, 100, 150 and 200 pN (scripts/plot.py runtime-vs-error computes the errors, the Pareto
// front and the fits). What varies: the solver (Newton, L-BFGS, FIRE, the damped CGMD run), the
// stopping tolerance (RMS force residual per step), the number of load steps and the network
// (icosahedron levels 3-6, 642 to 40,962 vertices, coarse-grained so that mu, K and kappa stay
// the paper's; and the paper's 28,673-vertex decimated network).
//
//   build/bench/runtime_vs_error DIR [GROUP...]
//
// GROUP: reference, newton, steps, lbfgs, fire, cgmd, moduli, accuracy (all but accuracy if
// none). Results
// accumulate in DIR/runs.json, rewritten atomically after every run; a run already there is not
// repeated, so the groups may be run one at a time and an interrupted study goes on where it
// stopped. DIR/moduli.csv: the coarse-grained parameters of every network and the moduli the
// code measures with them (core/moduli.hpp), which must be the same at every level.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "base/atomic_file.hpp"
#include "core/moduli.hpp"
#include "studies/network.hpp"
#include "studies/observables.hpp"
#include "studies/tweezers.hpp"

using namespace erythro;
using Clock = std::chrono::steady_clock;

namespace {

struct Network {
  std::string name;  // "L3".."L6" (full icosahedron networks) or "paper"
  int level, vertices;
};

const std::vector<Network>& networks() {
  static const std::vector<Network> n = {
      {"L3", 3, 642}, {"L4", 4, 2562}, {"L5", 5, 10242}, {"L6", 6, 40962}, {"paper", 6, 28673}};
  return n;
}

struct Run {
  std::string network, solver;
  double residual_pN;
  int steps;
  double step_time_limit_s;
  std::string key() const {
    char b[128];
    std::snprintf(b, sizeof b, "%s/%s/%g/%d", network.c_str(), solver.c_str(), residual_pN, steps);
    return b;
  }
};

std::vector<Run> plan(const std::string& group) {
  std::vector<Run> runs;
  auto add = [&](const std::vector<std::string>& nets, const char* solver,
                 const std::vector<double>& tols, int steps, double limit) {
    for (const auto& n : nets)
      for (double t : tols) runs.push_back({n, solver, t, steps, limit});
  };
  if (group == "reference") add({"L6"}, "newton", {1e-8}, 4, 3600);
  if (group == "newton") {
    add({"L3", "L4", "L5", "L6"}, "newton", {1e-1, 1e-2, 1e-3, 1e-4, 1e-6}, 4, 600);
    add({"L3", "L4", "L5"}, "newton", {1e-8}, 4, 600);  // each level's converged curve
    add({"paper"}, "newton", {1e-3, 1e-6}, 4, 600);
  }
  if (group == "steps")
    for (int steps : {1, 2, 8, 20}) add({"L5"}, "newton", {1e-3}, steps, 600);
  if (group == "lbfgs") {
    add({"L3", "L4", "L5"}, "lbfgs", {1e-1, 1e-2, 1e-3, 1e-4}, 4, 300);
    add({"L6"}, "lbfgs", {1e-1, 1e-2}, 4, 300);
  }
  if (group == "fire") {
    add({"L3", "L4"}, "fire", {1e-1, 1e-2, 1e-3}, 4, 120);
    add({"L5"}, "fire", {1e-1, 1e-2, 1e-3, 1e-4}, 4, 120);
    add({"L6"}, "fire", {1e-1, 1e-3}, 4, 300);
  }
  if (group == "cgmd") {
    add({"L3"}, "cgmd", {1e-1, 1e-2, 1e-3}, 4, 60);
    add({"L4"}, "cgmd", {1e-1, 1e-2, 1e-3}, 4, 60);
  }
  return runs;
}

struct Start {
  studies::StartNetwork net;
  core::Parameters params;
};

Start make_start(const Network& n) {
  studies::NetworkSpec spec;
  spec.level = n.level;
  spec.vertices = n.vertices;
  spec.shape = "biconcave";
  Start s{studies::make_network(spec), core::Parameters::tweezers()};
  s.params.reference = core::Reference::per_link;
  if (s.net.coarse_grain) s.params = s.params.coarse_grained(s.net.mean_link_nm);
  return s;
}

// The "accuracy" group: the certified ending's error estimates against the true errors. Each run
// ramps 0 to 200 pN in 4 steps under one stopping rule (an accuracy, or a residual as in the
// other groups); after every step its state is copied and continued by Newton to 1e-9 pN RMS,
// the minimum that state belongs to (the cell has metastable minima below 150 pN, so a tight
// run of its own could end in another), and the diameters' true errors are taken against it.
// The ramp goes on from the loose state. DIR/accuracy.json, rewritten after every run.
void accuracy_study(const std::string& dir,
                    const std::function<const Start&(const std::string&)>& start_of) {
  const std::string file = dir + "/accuracy.json";
  nlohmann::json all = nlohmann::json::array();
  if (std::filesystem::exists(file)) all = nlohmann::json::parse(std::ifstream(file));
  std::set<std::string> done;
  for (const auto& r : all) done.insert(r.at("key").get<std::string>());
  struct Rule {
    std::string network, solver, kind;
    double value;
  };
  std::vector<Rule> rules;
  for (const char* net : {"L3", "L4", "L5"})
    for (double a : {1e-2, 1e-3, 1e-4, 1e-5, 1e-6}) rules.push_back({net, "newton", "accuracy", a});
  for (const char* net : {"L3", "L4"})
    for (double a : {1e-2, 1e-3, 1e-4}) rules.push_back({net, "lbfgs", "accuracy", a});
  for (double a : {1e-2, 1e-3}) rules.push_back({"L3", "fire", "accuracy", a});
  for (const char* net : {"L3", "L4", "L5"})
    for (double r : {1e-1, 1e-2, 1e-3}) rules.push_back({net, "newton", "residual", r});
  for (const char* net : {"L3", "L4"})
    for (double r : {1e-1, 1e-2, 1e-3}) rules.push_back({net, "lbfgs", "residual", r});
  for (const Rule& rule : rules) {
    char key[128];
    std::snprintf(key, sizeof key, "%s/%s/%s/%g", rule.network.c_str(), rule.solver.c_str(),
                  rule.kind.c_str(), rule.value);
    if (done.count(key)) continue;
    const Start& s = start_of(rule.network);
    const std::vector<core::PointLoad> unit = core::tweezers_loads(s.net.surface.x, 1.0);
    studies::Stopping stop;
    if (rule.kind == "residual")
      stop.accuracy = 0, stop.residual_pN = rule.value;
    else
      stop.accuracy = rule.value;
    studies::Stopping tight;
    tight.accuracy = 0;
    tight.residual_pN = 1e-9;
    mesh::Points x = s.net.surface.x;
    minimizers::Newton newton, polish;
    nlohmann::json points = nlohmann::json::array();
    double wall = 0;
    bool converged = true;
    for (int k = 0; k <= 4; ++k) {
      std::vector<core::PointLoad> loads = unit;
      for (auto& l : loads) l.force *= 50.0 * k;
      const core::Energy energy(s.net.surface.topology, s.params, s.net.reference, loads);
      const studies::CellGoal goal(energy, studies::CellGoal::Set::tweezers, unit);
      studies::RelaxSettings rs;
      rs.solver = studies::solver_from_string(rule.solver);
      rs.goal = &goal;
      rs.tolerances.max_iterations = 100000000;
      rs.tolerances.max_wall_s = 600;
      stop.apply_to(rs);
      const auto t0 = Clock::now();
      const minimizers::Report r = studies::relax(energy, x, rs, &newton);
      wall += std::chrono::duration<double>(Clock::now() - t0).count();
      converged = converged && minimizers::converged(r);
      mesh::Points y = x;
      studies::RelaxSettings ts;
      ts.goal = &goal;
      ts.tolerances.max_iterations = 100000;
      tight.apply_to(ts);
      const minimizers::Report t = studies::relax(energy, y, ts, &polish);
      const studies::Diameters d = studies::tweezers_diameters(x, unit),
                               e = studies::tweezers_diameters(y, unit);
      auto est = [&](const char* name) {
        for (const auto& q : r.estimates)
          if (q.name == name) return nlohmann::json(q.error);
        return nlohmann::json();
      };
      points.push_back({{"force_pN", 50.0 * k},
                        {"axial_um", d.axial_um},
                        {"axial_err_um", est("axial_um")},
                        {"axial_true_um", e.axial_um},
                        {"transverse_um", d.transverse_um},
                        {"transverse_err_um", est("transverse_um")},
                        {"transverse_true_um", e.transverse_um},
                        {"minimum", minimizers::to_string(r.minimum)},
                        {"stop", minimizers::to_string(r.stop)},
                        {"reference_stop", minimizers::to_string(t.stop)},
                        {"residual_rms_pN", r.residual_rms_pN},
                        {"wall_s", r.wall_s}});
    }
    all.push_back({{"key", key},
                   {"network", rule.network},
                   {"vertices", s.net.surface.topology.num_vertices()},
                   {"solver", rule.solver},
                   {"rule", rule.kind},
                   {"value", rule.value},
                   {"wall_s", wall},
                   {"converged", converged},
                   {"points", points}});
    write_atomically(file, [&](std::ostream& os) { os << all.dump(1) << '\n'; });
    std::printf("%-28s %7.1f s  %s\n", key, wall, converged ? "converged" : "NOT CONVERGED");
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: runtime_vs_error DIR "
                 "[reference|newton|steps|lbfgs|fire|cgmd|moduli|accuracy]...\n");
    return 2;
  }
  const std::string dir = argv[1];
  std::vector<std::string> groups(argv + 2, argv + argc);
  if (groups.empty()) groups = {"moduli", "reference", "newton", "steps", "lbfgs", "fire", "cgmd"};
  std::filesystem::create_directories(dir);
  const std::string runs_file = dir + "/runs.json";
  nlohmann::json all = nlohmann::json::array();
  if (std::filesystem::exists(runs_file)) all = nlohmann::json::parse(std::ifstream(runs_file));
  std::set<std::string> done;
  for (const auto& r : all) done.insert(r.at("key").get<std::string>());

  std::map<std::string, Start> starts;  // built once per network
  auto start_of = [&](const std::string& name) -> const Start& {
    auto it = starts.find(name);
    if (it != starts.end()) return it->second;
    for (const Network& n : networks())
      if (n.name == name) return starts.emplace(name, make_start(n)).first->second;
    throw std::runtime_error("unknown network " + name);
  };

  for (const std::string& group : groups) {
    if (group == "accuracy") {
      accuracy_study(dir, start_of);
      continue;
    }
    if (group == "moduli") {
      // The coarse-graining rule of docs/model.md, checked numerically: the moduli measured
      // from each level's parameters.
      std::string csv =
          "network,vertices,L0_nm,p_nm,Lmax_nm,k_bend_kBT,mu_uN_per_m,K_uN_per_m,kappa_J,"
          "mu_closed_form,K_closed_form,kappa_closed_form\n";
      for (const Network& n : networks()) {
        const Start& s = start_of(n.name);
        const core::Moduli m = core::homogenized_moduli(s.params);
        char line[512];
        std::snprintf(line, sizeof line,
                      "%s,%d,%.6g,%.6g,%.6g,%.6g,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g\n", n.name.c_str(),
                      s.net.surface.topology.num_vertices(), s.params.L0_nm, s.params.p_nm,
                      s.params.lmax_nm(), s.params.k_bend_kBT, m.mu_uN_per_m.measured,
                      m.K_uN_per_m.measured, m.kappa_J.measured, m.mu_uN_per_m.closed_form,
                      m.K_uN_per_m.closed_form, m.kappa_J.closed_form);
        std::printf("moduli %s", line);
        csv += line;
      }
      write_atomically(dir + "/moduli.csv", [&](std::ostream& os) { os << csv; });
      continue;
    }
    const std::vector<Run> runs = plan(group);
    if (runs.empty()) {
      std::fprintf(stderr, "runtime_vs_error: unknown group '%s'\n", group.c_str());
      return 2;
    }
    for (const Run& run : runs) {
      if (done.count(run.key())) continue;
      const Start& s = start_of(run.network);
      studies::RampSettings rs;
      rs.force_max_pN = 200;
      rs.steps = run.steps;
      rs.relax.solver = studies::solver_from_string(run.solver);
      rs.relax.tolerances.residual_rms_pN = run.residual_pN;
      rs.relax.tolerances.max_iterations = 100000000;
      rs.relax.tolerances.max_wall_s = run.step_time_limit_s;
      rs.progress = false;
      const std::string tmp = dir + "/ramp";
      std::filesystem::create_directories(tmp);
      const auto t0 = Clock::now();
      const studies::RampResult r =
          tweezers_ramp(s.net.surface, s.net.reference, s.params, rs, tmp);
      const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
      nlohmann::json points = nlohmann::json::array();
      int iterations = 0, evaluations = 0;
      for (const auto& step : r.steps) {
        points.push_back({{"force_pN", step.at("force_pN")},
                          {"axial_um", step.at("axial_um")},
                          {"transverse_um", step.at("transverse_um")},
                          {"energy_pN_nm", step.at("energy_pN_nm")},  // by term
                          {"residual_rms_pN", step.at("residual_rms_pN")},
                          {"stop", step.at("stop_reason")}});
        iterations += step.at("iterations").get<int>();
        evaluations += step.at("evaluations").get<int>();
      }
      all.push_back({{"key", run.key()},
                     {"network", run.network},
                     {"vertices", s.net.surface.topology.num_vertices()},
                     {"solver", run.solver},
                     {"residual_pN", run.residual_pN},
                     {"steps", run.steps},
                     {"wall_s", wall},
                     {"iterations", iterations},
                     {"evaluations", evaluations},
                     {"converged", r.converged},
                     {"points", points}});
      done.insert(run.key());
      write_atomically(runs_file, [&](std::ostream& os) { os << all.dump(1) << '\n'; });
      std::printf("%-28s %6.1f s  %s  axial(200) %.5f um  transverse(200) %.5f um\n",
                  run.key().c_str(), wall, r.converged ? "converged" : "NOT CONVERGED",
                  r.curve.back().axial_um, r.curve.back().transverse_um);
      std::fflush(stdout);
    }
  }
}
