#pragma once
// Equilibrium shapes: relaxing a network under Eq. 1 with either minimizer, and the numbers a
// relaxed shape is reported by.
#include <exception>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "core/energy.hpp"
#include "mesh/surface.hpp"
#include "minimizers/certify.hpp"
#include "minimizers/newton.hpp"
#include "minimizers/solver.hpp"
#include "studies/settings.hpp"

namespace erythro::studies {

// Newton (CHOLMOD), L-BFGS (NLopt), FIRE (damped MD with the CGMD mass and time step), or the
// damped CGMD run (the paper's zero-temperature path, minimizers::damped_cgmd).
enum class SolverKind { newton, lbfgs, fire, cgmd };
SolverKind solver_from_string(const std::string& name);  // one of solver_names()
const char* to_string(SolverKind kind);
const std::vector<std::string>& solver_names();  // "newton", "lbfgs", "fire", "cgmd"

struct RelaxSettings {
  SolverKind solver = SolverKind::newton;
  // Newton's globalization (minimizers/newton.hpp): trust region (default) or the
  // Levenberg-Marquardt line search it replaced, kept for comparison.
  minimizers::Globalization globalization = minimizers::Globalization::trust_region;
  // When a relaxation is converged (minimizers/solver.hpp): the force residual, the Newton
  // decrement, and tolerances.accuracy_rel > 0 for the goal's error estimates. Its goal is
  // ignored: relax sets it to `goal`.
  minimizers::Tolerances tolerances;
  // The observables whose error estimates every relaxation reports (and, with accuracy_rel,
  // stops on); null: the cell's shape (CellGoal::Set::shape of the energy).
  const minimizers::Goal* goal = nullptr;
  // The certified ending: verification, its threshold, escapes from saddles, refinements.
  minimizers::CertifyOptions certify;
  int lbfgs_memory = 10;
  std::ostream* log = nullptr;  // progress lines, if set
  // If set, polled after each Newton iteration (FIRE: every 1000 steps; L-BFGS: not at all, as
  // NLopt cannot be left by an exception): when it returns true, relax throws RelaxStopped.
  // E.g. studies::interrupted, so that SIGINT need not wait for the end of a long relaxation.
  std::function<bool()> stop;
};

// How a study's relaxations stop (docs/cli.md, "Stopping and certification"), the same for
// every study: by default when every reported observable's error estimate is below 1e-4 of its
// value, at a verified local minimum. A residual given alone replaces the accuracy rule.
struct Stopping {
  double accuracy = 1e-4;  // relative, on the error estimates (0: off)
  double residual_pN = std::numeric_limits<double>::infinity();  // RMS force residual (inf: off)
  double decrement_kBT = 0;                                      // Newton decrement (0: off)
  bool verify = true;  // the second-order check; false: outputs say "unverified"
  void apply_to(RelaxSettings& settings) const;
  nlohmann::json to_json() const;  // {"accuracy", "residual_pN", "decrement_kBT", "verify"}
  // A residual given without an accuracy replaces the accuracy rule: given by the caller (a
  // flag, a keyword) or in the scene's `table` (empty: none).
  void residual_alone(const Scene& scene, const std::string& table, bool accuracy_given,
                      bool residual_given);
};
// The stopping keys of every study's scene table ([stretch] accuracy, ...) and their flags
// (docs/cli.md, "Stopping and certification").
const std::vector<Setting<Stopping>>& stopping_settings();

// Thrown by relax when RelaxSettings::stop says so; x is then as it was before the call.
struct RelaxStopped : std::exception {
  const char* what() const noexcept override { return "relaxation stopped"; }
};

// Relaxes x in place, with the certified ending (minimizers/certify.hpp): the report says
// whether the end state is a verified minimum, with its lowest eigenvalue and the goal's error
// estimates. A Newton solver may be passed to reuse its symbolic factorization across calls
// (load steps).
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
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();  // the shortest principal axis (unit)
};
// `diameter` false: leave diameter_um 0 (it costs O(N^2)). With `axis`, the thickness and the
// centre line are taken along it instead of the shortest principal axis (an error estimate
// holds the axis of the state it estimates: a sphere's is arbitrary, and would jump).
ShapeMetrics shape_metrics(const mesh::Topology& topology, const mesh::Points& x,
                           bool diameter = true, const Eigen::Vector3d* axis = nullptr);
// The two vertices farthest apart (the diameter's), the lower indices on ties. O(N^2).
std::pair<int, int> farthest_pair(const mesh::Points& x);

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
