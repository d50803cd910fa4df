// Newton on non-convex paths (docs/performance.md, "Newton on non-convex paths"): the
// trust-region Newton against the Levenberg-Marquardt line search it replaced, and against
// L-BFGS, from the same starts to the same certified ending (a verified minimum, every
// observable's error estimate below 1e-4 relative; minimizers/certify.hpp). One run each:
//   demo_f0      the paper's 28,673-vertex network on the biconcave surface, stress-free there,
//                relaxed at F = 0 (the first step of scripts/demo.sh)
//   fig4_eq15    the same start with Eq. 15 bending (erythro fig4's second relaxation)
//   deflate_10k  the 10,242-vertex sphere deflated to reduced volume 0.65 in one step
//                (deflation set, per-link reference)
//   ramp         the default tweezers ramp (studies/scenes/fig8.toml: 0 to 200 pN, 10 steps)
// Prints one Markdown row per (case, solver).
//   build/bench/newton_paths [CASE|SOLVER|--lbfgs-limit S|--accuracy R|--log]...
// SOLVER: newton (trust region), newton-lm, lbfgs; all cases and solvers if none are named.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <set>
#include <string>
#include <vector>

#include "core/energy.hpp"
#include "studies/network.hpp"
#include "studies/relax.hpp"
#include "studies/tweezers.hpp"

using namespace erythro;
using Clock = std::chrono::steady_clock;

namespace {

struct Case {
  std::string name;
  mesh::Surface start;
  mesh::Points reference;
  core::Parameters params;
};

Case make_case(const std::string& name) {
  Case c{name, {}, {}, core::Parameters::tweezers()};
  studies::NetworkSpec spec;  // the paper's network on the biconcave surface
  if (name == "deflate_10k") {
    spec.level = 5, spec.vertices = 10242, spec.shape = "sphere";
    c.params = core::Parameters::deflation();
  }
  const studies::StartNetwork n = studies::make_network(spec);
  c.start = n.surface;
  c.reference = n.reference;
  c.params.reference = core::Reference::per_link;
  if (name == "fig4_eq15") c.params.bending = core::BendingModel::eq15;
  if (name == "deflate_10k")
    c.params.volume_desired_nm3 = 0.65 * mesh::enclosed_volume(c.start.topology, c.start.x);
  return c;
}

studies::RelaxSettings settings_for(const std::string& solver, double accuracy,
                                    double lbfgs_limit_s) {
  studies::RelaxSettings s;
  s.solver = solver == "lbfgs" ? studies::SolverKind::lbfgs : studies::SolverKind::newton;
  if (solver == "newton-lm") s.globalization = minimizers::Globalization::levenberg_marquardt;
  s.tolerances.residual_rms_pN = std::numeric_limits<double>::infinity();
  s.tolerances.accuracy_rel = accuracy;
  s.tolerances.max_iterations = 100000000;
  if (solver == "lbfgs") s.tolerances.max_wall_s = lbfgs_limit_s;
  return s;
}

void row(const std::string& c, const std::string& solver, const minimizers::Report& r,
         double wall) {
  std::printf(
      "| %s | %s | %d | %d | %d | %d | %d | %.2f | %.2f / %.2f / %.2f / %.2f / %.2f | %s | %.3g | "
      "%.2e | %.10e | %s |\n",
      c.c_str(), solver.c_str(), r.iterations, r.evaluations, r.factorizations, r.pcg_iterations,
      r.escapes, wall, r.time.assembly, r.time.factorization, r.time.solve, r.time.line_search,
      r.time.certificate, minimizers::to_string(r.minimum), r.lowest_eigenvalue, r.residual_rms_pN,
      r.energy, minimizers::to_string(r.stop));
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::set<std::string> cases, solvers;
  double lbfgs_limit = 600, accuracy = 1e-4;
  bool log = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--lbfgs-limit" && i + 1 < argc) {
      lbfgs_limit = std::atof(argv[++i]);
    } else if (a == "--accuracy" && i + 1 < argc) {
      accuracy = std::atof(argv[++i]);
    } else if (a == "--log") {
      log = true;
    } else if (a == "newton" || a == "newton-lm" || a == "lbfgs") {
      solvers.insert(a);
    } else if (a == "demo_f0" || a == "fig4_eq15" || a == "deflate_10k" || a == "ramp") {
      cases.insert(a);
    } else {
      std::fprintf(stderr, "newton_paths: unknown argument '%s'\n", a.c_str());
      return 2;
    }
  }
  if (cases.empty()) cases = {"demo_f0", "fig4_eq15", "deflate_10k", "ramp"};
  if (solvers.empty()) solvers = {"newton", "newton-lm", "lbfgs"};
  std::printf(
      "| case | solver | iterations | evaluations | factorizations | CG | escapes | wall s | "
      "assembly / factorization / solve / line search / certificate s | minimum | lowest "
      "eigenvalue pN/nm | residual pN | energy pN nm | stop |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const std::string name : {"demo_f0", "fig4_eq15", "deflate_10k", "ramp"}) {
    if (!cases.count(name)) continue;
    const Case c = make_case(name);
    for (const std::string solver : {"newton", "newton-lm", "lbfgs"}) {
      if (!solvers.count(solver)) continue;
      studies::RelaxSettings s = settings_for(solver, accuracy, lbfgs_limit);
      if (log) s.log = &std::cerr;
      const auto t0 = Clock::now();
      if (name != "ramp") {
        const core::Energy e(c.start.topology, c.params, c.reference);
        mesh::Points x = c.start.x;
        const minimizers::Report r = studies::relax(e, x, s);
        row(name, solver, r, std::chrono::duration<double>(Clock::now() - t0).count());
        continue;
      }
      studies::RampSettings rs;
      rs.relax = s;
      rs.progress = false;
      const std::string dir = std::filesystem::temp_directory_path() /
                              ("erythro_newton_paths_" + std::to_string(::getpid()));
      std::filesystem::create_directories(dir);
      const studies::RampResult rr = tweezers_ramp(c.start, c.reference, c.params, rs, dir);
      std::filesystem::remove_all(dir);
      minimizers::Report sum;
      sum.solver = solver;
      sum.minimum = rr.converged ? minimizers::Minimum::verified : minimizers::Minimum::unverified;
      sum.stop = minimizers::StopReason::accuracy;
      for (const auto& st : rr.steps) {
        sum.iterations += st.at("iterations").get<int>();
        sum.evaluations += st.at("evaluations").get<int>();
        sum.factorizations += st.at("factorizations").get<int>();
        sum.pcg_iterations += st.at("pcg_iterations").get<int>();
        sum.escapes += st.at("escapes").get<int>();
        const auto& t = st.at("time_s");
        sum.time.assembly += t.at("assembly").get<double>();
        sum.time.factorization += t.at("factorization").get<double>();
        sum.time.solve += t.at("solve").get<double>();
        sum.time.line_search += t.at("line_search").get<double>();
        sum.time.certificate += t.at("certificate").get<double>();
        sum.energy = st.at("energy_pN_nm").at("total").get<double>();
        sum.residual_rms_pN = st.at("residual_rms_pN").get<double>();
        if (!st.at("converged").get<bool>()) sum.stop = minimizers::StopReason::max_iterations;
      }
      row(name, solver, sum, std::chrono::duration<double>(Clock::now() - t0).count());
    }
  }
}
