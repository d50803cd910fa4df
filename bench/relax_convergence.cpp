// Time to converge: Newton (CHOLMOD) against L-BFGS (NLopt) from the same start to the same
// force residual, on icosahedron networks of 2,562, 10,242 and 40,962 vertices and the paper's
// 28,673-vertex decimated network (docs/performance.md). Scene: the tweezers parameter set,
// coarse-grained to each network's mean link length, stretched by F = 50 pN from the sphere.
// Prints one Markdown table row per (network, solver).
//   build/bench/relax_convergence [residual_pN=1e-6] [lbfgs_time_limit_s=600] [networks=all]
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/energy.hpp"
#include "mesh/generators.hpp"
#include "minimizers/lbfgs.hpp"
#include "minimizers/newton.hpp"
#include "studies/network.hpp"

using namespace erythro;

int main(int argc, char** argv) {
  const double residual = argc > 1 ? std::atof(argv[1]) : 1e-6;
  const double lbfgs_limit = argc > 2 ? std::atof(argv[2]) : 600;
  const std::string which = argc > 3 ? argv[3] : "all";
  struct Net {
    std::string name;
    mesh::Surface s;
  };
  std::vector<Net> nets;
  const double R = mesh::Eq14Surface::sphere().R;
  if (which == "all" || which == "2562") nets.push_back({"icosphere 2,562", mesh::icosphere(4, R)});
  if (which == "all" || which == "10242")
    nets.push_back({"icosphere 10,242", mesh::reorder_for_locality(mesh::icosphere(5, R))});
  if (which == "all" || which == "28673")
    nets.push_back({"decimated 28,673", studies::paper_network(1)});
  if (which == "all" || which == "40962")
    nets.push_back({"icosphere 40,962", mesh::reorder_for_locality(mesh::icosphere(6, R))});
  std::printf(
      "| network | solver | iterations | evaluations | factorizations | PCG | wall s | "
      "assembly | factorization | solves | line search | residual pN | energy pN nm |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Net& n : nets) {
    core::Parameters p = core::Parameters::tweezers();
    const double L0 = studies::mean_link_length(n.s);
    if (studies::needs_coarse_graining(L0, p.L0_nm)) p = p.coarse_grained(L0);
    const core::Energy e(n.s.topology, p, n.s.x, core::tweezers_loads(n.s.x, 50.0));
    const minimizers::EnergyProblem problem(e);
    minimizers::Tolerances tol;
    tol.residual_rms_pN = residual;
    for (const char* solver : {"newton", "lbfgs"}) {
      Eigen::VectorXd x = minimizers::flat(n.s.x);
      minimizers::Report r;
      if (std::string(solver) == "newton") {
        minimizers::NewtonOptions o;
        o.tolerances = tol;
        r = minimizers::Newton(o).minimize(problem, x);
      } else {
        minimizers::LbfgsOptions o;
        o.tolerances = tol;
        o.tolerances.max_iterations = 10000000;
        o.tolerances.max_wall_s = lbfgs_limit;
        r = minimizers::lbfgs(problem, x, o);
      }
      std::printf(
          "| %s | %s | %d | %d | %d | %d | %.2f | %.2f | %.2f | %.2f | %.2f | %.2e (%s) | "
          "%.10e |\n",
          n.name.c_str(), solver, r.iterations, r.evaluations, r.factorizations, r.pcg_iterations,
          r.wall_s, r.time.assembly, r.time.factorization, r.time.solve, r.time.line_search,
          r.residual_rms_pN, minimizers::to_string(r.stop), r.energy);
      std::fflush(stdout);
    }
  }
}
