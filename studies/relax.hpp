#pragma once
// Equilibrium shapes: relaxing a network under Eq. 1 with either minimizer, and the numbers a
// relaxed shape is reported by.
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "core/energy.hpp"
#include "minimizers/newton.hpp"
#include "minimizers/solver.hpp"

namespace erythro::studies {

enum class SolverKind { newton, lbfgs };
SolverKind solver_from_string(const std::string& name);  // "newton" or "lbfgs"

struct RelaxSettings {
  SolverKind solver = SolverKind::newton;
  minimizers::Tolerances tolerances;
  int lbfgs_memory = 10;
  std::ostream* log = nullptr;  // progress lines, if set
};

// Relaxes x in place. A Newton solver may be passed to reuse its symbolic factorization across
// calls (load steps).
minimizers::Report relax(const core::Energy& energy, mesh::Points& x, const RelaxSettings& settings,
                         minimizers::Newton* newton = nullptr);

// Diameter: the largest vertex-to-vertex distance. Thickness: the extent along the shortest
// principal axis of the vertices. Centre thickness: the same extent over the vertices within
// a tenth of the half-diameter of that axis (through the centroid), i.e. across the dimple.
struct ShapeMetrics {
  double diameter_um = 0, thickness_um = 0, center_thickness_um = 0;
};
ShapeMetrics shape_metrics(const mesh::Points& x);

// {"solver", "stop_reason", "message", "iterations", "evaluations", "factorizations",
//  "pcg_iterations", "wall_s", "time_s": {...}}
nlohmann::json report_json(const minimizers::Report& r);

// The `erythro relax` summary (docs/cli.md): the `erythro energy` report at x, the solver report,
// "residual_rms_pN", "residual_max_pN" and the shape metrics.
nlohmann::json relax_summary(const core::Energy& energy, const mesh::Points& x,
                             const minimizers::Report& r);

}  // namespace erythro::studies
