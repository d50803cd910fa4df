#pragma once
// Equilibrium shapes: relaxing a network under Eq. 1 with either minimizer, and the numbers a
// relaxed shape is reported by.
#include <exception>
#include <functional>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "core/energy.hpp"
#include "mesh/surface.hpp"
#include "minimizers/newton.hpp"
#include "minimizers/solver.hpp"

namespace erythro::studies {

// Newton (CHOLMOD), L-BFGS (NLopt), FIRE (damped MD with the CGMD mass and time step), or the
// damped CGMD run (the paper's zero-temperature path, minimizers::damped_cgmd).
enum class SolverKind { newton, lbfgs, fire, cgmd };
SolverKind solver_from_string(const std::string& name);  // one of solver_names()
const char* to_string(SolverKind kind);
const std::vector<std::string>& solver_names();  // "newton", "lbfgs", "fire", "cgmd"

struct RelaxSettings {
  SolverKind solver = SolverKind::newton;
  minimizers::Tolerances tolerances;
  int lbfgs_memory = 10;
  std::ostream* log = nullptr;  // progress lines, if set
  // If set, polled after each Newton iteration (FIRE: every 1000 steps; L-BFGS: not at all, as
  // NLopt cannot be left by an exception): when it returns true, relax throws RelaxStopped.
  // E.g. studies::interrupted, so that SIGINT need not wait for the end of a long relaxation.
  std::function<bool()> stop;
};

// Thrown by relax when RelaxSettings::stop says so; x is then as it was before the call.
struct RelaxStopped : std::exception {
  const char* what() const noexcept override { return "relaxation stopped"; }
};

// Relaxes x in place. A Newton solver may be passed to reuse its symbolic factorization across
// calls (load steps).
minimizers::Report relax(const core::Energy& energy, mesh::Points& x, const RelaxSettings& settings,
                         minimizers::Newton* newton = nullptr);

// Diameter: the largest vertex-to-vertex distance. Thickness: the extent of the vertices along
// their shortest principal axis. Centre thickness: the distance between the outermost points
// where the line through the centroid along that axis crosses the surface, i.e. across the
// dimple (0 if it crosses fewer than twice). Dimple depths: on each side, from the outermost
// vertex to that crossing; their sum is thickness - centre thickness, and their asymmetry
// |top - bottom| / (top + bottom) is about 0 for a shape symmetric top to bottom (discocyte)
// and about 1 for a cup (stomatocyte), dimpled on one side only.
struct ShapeMetrics {
  double diameter_um = 0, thickness_um = 0, center_thickness_um = 0;
  double dimple_depth_um = 0, dimple_asymmetry = 0;
  int center_crossings = 0;
};
ShapeMetrics shape_metrics(const mesh::Topology& topology, const mesh::Points& x);

// Whether the surface passes through itself: "" if not, else which triangles cross
// (mesh/self_intersection.hpp). Eq. 1 has no self-contact term, so a minimizer can converge to a
// shape that is a minimum of the energy and still no cell (a sphere deflated in one step to
// reduced volume 0.5 does; bench/stress_study). O(T log T): 0.16 s at 40,962 vertices.
std::string self_intersection(const mesh::Topology& topology, const mesh::Points& x);

// {"solver", "stop_reason", "message", "iterations", "evaluations", "factorizations",
//  "pcg_iterations", "wall_s", "time_s": {...}}
nlohmann::json report_json(const minimizers::Report& r);

// The `erythro relax` summary (docs/cli.md): the `erythro energy` report at x, the solver report,
// "residual_rms_pN", "residual_max_pN", the shape metrics, and "self_intersecting" (with
// "self_intersection", the crossing triangles, when true).
nlohmann::json relax_summary(const core::Energy& energy, const mesh::Points& x,
                             const minimizers::Report& r);

}  // namespace erythro::studies
