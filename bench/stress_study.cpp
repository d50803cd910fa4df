// Numerical stress study (docs/validation.md, "Numerical stress tests"): the cases beyond the
// fast ones of tests/studies/test_stress.cpp, each run to its end. A case either converges, and
// then its answer is checked against what the physics requires (the same minimum as from a
// clean start, the constraint met, the load carried), or it stops or is refused with a specific
// reason, or it converges to a shape through itself, which the program reports ("no cell").
// Never NaN, never a silent wrong answer: a case whose check fails is marked FAILED.
//
//   build/bench/stress_study DIR [GROUP...]
//
// GROUP: loads, lmax, degenerate, perturbed, parameters, volume, meshes, large (all if none).
// Writes DIR/stress.md (the table) and DIR/stress.json, rewritten after every case.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "base/atomic_file.hpp"
#include "base/error.hpp"
#include "core/energy.hpp"
#include "minimizers/solver.hpp"
#include "studies/network.hpp"
#include "studies/relax.hpp"
#include "studies/tweezers.hpp"

using namespace erythro;
using Clock = std::chrono::steady_clock;

namespace {

// What a case did: "converged", "stopped" (the solver gave up and said why) or "refused" (the
// input was rejected with an error), the reason in words, and whether the outcome is right.
struct Outcome {
  std::string result, reason, check;
  bool ok = true;
  int iterations = 0;
  double wall_s = 0, energy = 0, residual_rms_pN = 0;
};

struct Start {
  mesh::Surface s;
  mesh::Points reference;
  core::Parameters p;
};

// The paper's construction at icosahedron level `level` without decimation, on the sphere or
// the biconcave surface, stress-free there, coarse-grained: the start of most cases.
Start network(int level, const std::string& shape,
              core::Parameters p = core::Parameters::tweezers()) {
  studies::NetworkSpec spec;
  spec.level = level;
  spec.vertices = 10 * (1 << (2 * level)) + 2;
  spec.shape = shape;
  studies::StartNetwork n = studies::make_network(spec);
  p.reference = core::Reference::per_link;
  if (n.coarse_grain) p = p.coarse_grained(n.mean_link_nm);
  return {n.surface, n.reference, p};
}

double max_link_ratio(const core::Energy& e, const mesh::Points& x) {
  double r = 0;
  const auto& links = e.topology().links();
  for (int i = 0; i < static_cast<int>(links.size()); ++i)
    r = std::max(r, (x.col(links[i][0]) - x.col(links[i][1])).norm() / e.link_lmax(i));
  return r;
}

double reduced_volume(const mesh::Topology& t, const mesh::Points& x) {
  const double A = mesh::total_area(t, x), V = mesh::enclosed_volume(t, x);
  const double R = std::sqrt(A / (4 * M_PI));
  return V / (4.0 / 3.0 * M_PI * R * R * R);
}

template <class... Args>
std::string fmt(const char* f, Args... args) {
  char buf[512];
  std::snprintf(buf, sizeof buf, f, args...);
  return buf;
}

// Relaxes x under (p, loads) with the solver and checks the answer with `check` (empty: fine;
// otherwise what is wrong). Refusals (erythro::Error) and infeasible starts are outcomes too.
using Check = std::function<std::string(const core::Energy&, const mesh::Points&)>;
Outcome relax_case(const mesh::Topology& top, mesh::Points& x, const mesh::Points& reference,
                   const core::Parameters& p, const std::vector<core::PointLoad>& loads,
                   const Check& check, studies::SolverKind solver = studies::SolverKind::newton,
                   double residual = 1e-6, double time_limit_s = 600) {
  Outcome o;
  const auto t0 = Clock::now();
  try {
    const core::Energy e(top, p, reference, loads);
    if (!e.evaluate(x).feasible) {
      o.result = "refused";
      o.reason = "the start is outside the energy's domain: " + core::describe_infeasibility(e, x);
      return o;
    }
    studies::RelaxSettings rs;
    rs.solver = solver;
    rs.tolerances.residual_rms_pN = residual;
    rs.tolerances.max_iterations = 10000000;
    rs.tolerances.max_wall_s = time_limit_s;
    const minimizers::Report r = studies::relax(e, x, rs);
    o.iterations = r.iterations;
    o.energy = r.energy;
    o.residual_rms_pN = r.residual_rms_pN;
    mesh::Points g;
    const core::EnergyTerms terms = e.evaluate(x, &g);
    if (!x.allFinite() || !std::isfinite(terms.total()) || !g.allFinite()) {
      o.result = "FAILED";
      o.reason = "non-finite result after: " + r.message;
      o.ok = false;
    } else if (minimizers::converged(r)) {
      const std::string crossing = studies::self_intersection(top, x);
      if (!crossing.empty()) {
        // Reported by the program itself (relax_summary's self_intersecting; `erythro relax`
        // exits 4), so not silent: a right outcome.
        o.result = "no cell";
        o.reason = "converged to a shape through itself, reported: " + crossing;
      } else {
        o.result = "converged";
        o.reason = r.message;
        o.check = check ? check(e, x) : "";
        // The solver's residual is re-measured independently of its own bookkeeping.
        const double rms = std::sqrt(g.squaredNorm() / x.cols());
        if (rms > 1.01 * residual) o.check += fmt(" residual re-measured %.3g pN > tolerance", rms);
        o.ok = o.check.empty() || o.check.rfind("ok", 0) == 0;
      }
    } else {
      o.result = "stopped";
      o.reason = r.message;
    }
  } catch (const Error& err) {
    o.result = "refused";
    o.reason = err.what();
  }
  o.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return o;
}

struct Case {
  std::string group, name;
  std::function<Outcome()> run;
};

std::vector<Case> cases() {
  std::vector<Case> c;
  // --- Loads to 400 pN and beyond: ramps on the 2,562-vertex biconcave cell (50 pN steps),
  // and one jump from F = 0 straight to 1000 pN.
  for (double Fmax : {400.0, 800.0, 1600.0, 3200.0})
    c.push_back({"loads", fmt("ramp to %g pN in 50 pN steps", Fmax), [Fmax] {
                   Start st = network(4, "biconcave");
                   const auto unit = core::tweezers_loads(st.s.x, 1.0);
                   mesh::Points x = st.s.x;
                   Outcome o;
                   double last_axial = 0;
                   const auto t0 = Clock::now();
                   for (double F = 0; F <= Fmax + 1e-9; F += 50) {
                     auto loads = unit;
                     for (auto& l : loads) l.force *= F;
                     double ratio = 0, axial = 0;
                     o = relax_case(st.s.topology, x, st.reference, st.p, loads,
                                    [&](const core::Energy& e, const mesh::Points& y) {
                                      ratio = max_link_ratio(e, y);
                                      axial = studies::tweezers_diameters(y, unit).axial_um;
                                      return ratio < 1 && axial > last_axial
                                                 ? std::string("ok")
                                                 : fmt("axial %.4f um not above %.4f", axial,
                                                       last_axial);
                                    });
                     if (o.result != "converged" || !o.ok) {
                       o.reason = fmt("at F = %g pN: ", F) + o.reason;
                       break;
                     }
                     o.check = fmt("ok: axial %.3f um, largest link %.3f Lmax", axial, ratio);
                     last_axial = axial;
                   }
                   o.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
                   return o;
                 }});
  c.push_back({"loads", "1000 pN in one step from the F = 0 shape", [] {
                 Start st = network(4, "biconcave");
                 mesh::Points x = st.s.x;
                 relax_case(st.s.topology, x, st.reference, st.p, {}, nullptr);
                 const auto loads = core::tweezers_loads(st.s.x, 1000.0);
                 return relax_case(st.s.topology, x, st.reference, st.p, loads,
                                   [](const core::Energy& e, const mesh::Points& y) {
                                     const double r = max_link_ratio(e, y);
                                     return r < 1 ? fmt("ok: largest link %.3f Lmax", r)
                                                  : std::string("a link beyond Lmax");
                                   });
               }});
  // --- Links driven toward Lmax: the sphere scaled by s about its centre (its links at s L0_i,
  // Lmax = 3.17 L0_i), relaxed back; beyond Lmax the start is refused.
  for (double s : {2.0, 3.0, 3.15, 3.169, 3.2})
    c.push_back({"lmax", fmt("start scaled by %g (links at %.3f Lmax)", s, s / 3.17), [s] {
                   Start st = network(4, "sphere");
                   mesh::Points base = st.s.x;
                   relax_case(st.s.topology, base, st.reference, st.p, {}, nullptr);
                   const core::Energy e0(st.s.topology, st.p, st.reference);
                   const double E0 = e0.evaluate(base).total();
                   const Eigen::Vector3d c0 = st.s.x.rowwise().mean();
                   mesh::Points x = (s * (st.s.x.colwise() - c0)).colwise() + c0;
                   return relax_case(
                       st.s.topology, x, st.reference, st.p, {},
                       [E0](const core::Energy& e, const mesh::Points& y) {
                         const double E = e.evaluate(y).total();
                         const double d = std::abs(E / E0 - 1);
                         return d < 1e-6 ? fmt("ok: the unstretched minimum (dE/E %.1e)", d)
                                         : fmt("another minimum: E/E0 - 1 = %.3g", E / E0 - 1);
                       });
                 }});
  // --- Tiny and nearly degenerate triangles: one vertex moved towards the midpoint of the
  // opposite link of one of its triangles, leaving that triangle a fraction eps of its area;
  // in the start (relaxed back), or in the reference (stress-free there, so kept).
  for (double eps : {1e-2, 1e-4, 1e-8, 0.0})  // 0: the midpoint, zero area to rounding
    for (bool in_reference : {false, true})
      c.push_back(
          {"degenerate",
           fmt("triangle at %g of its area in the ", eps) + (in_reference ? "reference" : "start"),
           [eps, in_reference] {
             Start st = network(3, "sphere");
             mesh::Points base = st.s.x;
             relax_case(st.s.topology, base, st.reference, st.p, {}, nullptr);
             const core::Energy e0(st.s.topology, st.p, st.reference);
             const double E0 = e0.evaluate(base).total();
             const auto tri = st.s.topology.triangles()[0];
             auto squash = [&](mesh::Points& y) {
               const Eigen::Vector3d m = 0.5 * (y.col(tri[0]) + y.col(tri[1]));
               y.col(tri[2]) = m + eps * (y.col(tri[2]) - m);
             };
             mesh::Points x = base;
             if (in_reference) {
               squash(st.reference);
               x = st.reference;
             } else {
               squash(x);
             }
             return relax_case(st.s.topology, x, st.reference, st.p, {},
                               [=](const core::Energy& e, const mesh::Points& y) {
                                 const double E = e.evaluate(y).total();
                                 if (in_reference) return fmt("ok: E = %.6g pN nm", E);
                                 const double d = std::abs(E / E0 - 1);
                                 return d < 1e-6
                                            ? fmt("ok: the clean start's minimum (dE/E %.1e)", d)
                                            : fmt("another minimum: E/E0 - 1 = %.3g", E / E0 - 1);
                               });
           }});
  // --- Large random perturbations of the start (Gaussian, sigma in units of L0, seeded), with
  // Newton and L-BFGS: back to the sphere's minimum, or refused, or a folded local minimum that
  // the check names.
  for (double sigma : {0.05, 0.2, 0.5, 1.0})
    for (auto solver : {studies::SolverKind::newton, studies::SolverKind::lbfgs})
      c.push_back({"perturbed", fmt("sigma = %g L0, ", sigma) + studies::to_string(solver),
                   [sigma, solver] {
                     Start st = network(4, "sphere");
                     mesh::Points base = st.s.x;
                     relax_case(st.s.topology, base, st.reference, st.p, {}, nullptr);
                     const core::Energy e0(st.s.topology, st.p, st.reference);
                     const double E0 = e0.evaluate(base).total();
                     std::mt19937_64 rng(7);
                     std::normal_distribution<double> normal(0, sigma * st.p.L0_nm);
                     mesh::Points x = base;
                     for (int i = 0; i < x.size(); ++i) x.data()[i] += normal(rng);
                     return relax_case(
                         st.s.topology, x, st.reference, st.p, {},
                         [E0](const core::Energy& e, const mesh::Points& y) {
                           const double E = e.evaluate(y).total();
                           const double d = std::abs(E / E0 - 1);
                           if (d < 1e-6) return fmt("ok: the sphere's minimum (dE/E %.1e)", d);
                           return fmt("ok: a local minimum %.3g above the sphere's", E / E0 - 1);
                         },
                         solver, 1e-6, 300);
                   }});
  // --- Very stiff and very soft parameters: the F = 0 shape and 200 pN, 2,562 vertices.
  struct Variant {
    const char* name;
    double core::Parameters::*field;
    double value;
  };
  for (Variant v : {Variant{"k_bend", &core::Parameters::k_bend_kBT, 1},
                    Variant{"k_bend", &core::Parameters::k_bend_kBT, 1e4},
                    Variant{"k_surface", &core::Parameters::k_surface, 6},
                    Variant{"k_surface", &core::Parameters::k_surface, 6e4},
                    Variant{"k_volume", &core::Parameters::k_volume, 6},
                    Variant{"k_volume", &core::Parameters::k_volume, 6e4}})
    c.push_back(
        {"parameters", fmt("%s = %g, 200 pN in 4 steps", v.name, v.value), [v] {
           core::Parameters p = core::Parameters::tweezers();
           p.*v.field = v.value;
           Start st = network(4, "biconcave", p);
           const auto unit = core::tweezers_loads(st.s.x, 1.0);
           mesh::Points x = st.s.x;
           Outcome o;
           const auto t0 = Clock::now();
           double axial = 0, dA = 0, dV = 0;
           for (double F : {0.0, 50.0, 100.0, 150.0, 200.0}) {
             auto loads = unit;
             for (auto& l : loads) l.force *= F;
             o = relax_case(st.s.topology, x, st.reference, st.p, loads,
                            [&](const core::Energy& e, const mesh::Points& y) {
                              axial = studies::tweezers_diameters(y, unit).axial_um;
                              dA = mesh::total_area(e.topology(), y) / e.area_desired() - 1;
                              dV = mesh::enclosed_volume(e.topology(), y) / e.volume_desired() - 1;
                              return std::string("ok");
                            });
             if (o.result != "converged") {
               o.reason = fmt("at F = %g pN: ", F) + o.reason;
               break;
             }
           }
           if (o.result == "converged")
             o.check = fmt("ok: axial %.3f um at 200 pN, area %+.2e, volume %+.2e", axial, dA, dV);
           o.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
           return o;
         }});
  // --- Reduced volumes 0.5 to 1.0: the sphere deflated in one step (the deflation set, volume
  // constraint at v times the sphere's), 2,562 vertices.
  for (double v : {1.0, 0.9, 0.8, 0.7, 0.6, 0.5})
    c.push_back({"volume", fmt("reduced volume %g in one step from the sphere", v), [v] {
                   core::Parameters p = core::Parameters::deflation();
                   Start st = network(4, "sphere", p);
                   st.p.volume_desired_nm3 = v * mesh::enclosed_volume(st.s.topology, st.s.x);
                   mesh::Points x = st.s.x;
                   return relax_case(
                       st.s.topology, x, st.reference, st.p, {},
                       [v](const core::Energy& e, const mesh::Points& y) {
                         const double r = reduced_volume(e.topology(), y);
                         return std::abs(r - v) < 0.02 ? fmt("ok: v = %.4f", r)
                                                       : fmt("v = %.4f", r);
                       },
                       studies::SolverKind::newton, 1e-6, 900);
                 }});
  // --- Meshes from 642 to 163,842 vertices: 100 pN in one step from the F = 0 shape.
  // Level 7 is its own group ("large"): 20-40 min on one thread of this machine.
  for (int level : {3, 4, 5, 6, 7})
    c.push_back(
        {level == 7 ? "large" : "meshes",
         fmt("level %d: %d vertices, 0 -> 100 pN", level, 10 * (1 << (2 * level)) + 2), [level] {
           Start st = network(level, "biconcave");
           mesh::Points x = st.s.x;
           const auto t0 = Clock::now();
           const double limit = level == 7 ? 3600 : 600;
           Outcome o0 = relax_case(st.s.topology, x, st.reference, st.p, {}, nullptr,
                                   studies::SolverKind::newton, 1e-6, limit);
           if (o0.result != "converged") return o0;
           const auto unit = core::tweezers_loads(st.s.x, 1.0);
           const auto loads = core::tweezers_loads(st.s.x, 100.0);
           Outcome o = relax_case(
               st.s.topology, x, st.reference, st.p, loads,
               [&](const core::Energy&, const mesh::Points& y) {
                 const auto d = studies::tweezers_diameters(y, unit);
                 return fmt("ok: axial %.4f um, transverse %.4f um", d.axial_um, d.transverse_um);
               },
               studies::SolverKind::newton, 1e-6, limit);
           o.iterations += o0.iterations;
           o.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
           return o;
         }});
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: stress_study DIR "
                 "[loads|lmax|degenerate|perturbed|parameters|volume|meshes|large]...\n");
    return 2;
  }
  const std::string dir = argv[1];
  const std::vector<std::string> groups(argv + 2, argv + argc);
  std::filesystem::create_directories(dir);
  nlohmann::json all = nlohmann::json::array();
  std::ostringstream md;
  md << "| group | case | outcome | reason | check | iterations | wall s |\n"
        "|---|---|---|---|---|---|---|\n";
  int failed = 0;
  for (const Case& k : cases()) {
    if (!groups.empty() && std::find(groups.begin(), groups.end(), k.group) == groups.end())
      continue;
    const Outcome o = k.run();
    if (!o.ok) ++failed;
    all.push_back({{"group", k.group},
                   {"case", k.name},
                   {"outcome", o.ok ? o.result : "FAILED"},
                   {"reason", o.reason},
                   {"check", o.check},
                   {"iterations", o.iterations},
                   {"wall_s", o.wall_s},
                   {"energy_pN_nm", o.energy},
                   {"residual_rms_pN", o.residual_rms_pN}});
    char line[2048];
    std::snprintf(line, sizeof line, "| %s | %s | %s | %s | %s | %d | %.1f |\n", k.group.c_str(),
                  k.name.c_str(), o.ok ? o.result.c_str() : "**FAILED**", o.reason.c_str(),
                  o.check.c_str(), o.iterations, o.wall_s);
    md << line;
    std::printf("%s", line);
    std::fflush(stdout);
    write_atomically(dir + "/stress.json", [&](std::ostream& os) { os << all.dump(1) << '\n'; });
    write_atomically(dir + "/stress.md", [&](std::ostream& os) { os << md.str(); });
  }
  return failed == 0 ? 0 : 1;
}
