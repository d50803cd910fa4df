#pragma once
// The optical-tweezers study (paper Figs. 6-8): the force ramp, its observables and the cross
// sections of the stretched cell.
#include <Eigen/Core>
#include <array>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/energy.hpp"
#include "core/parameter_derivatives.hpp"
#include "mesh/surface.hpp"
#include "studies/experiment.hpp"
#include "studies/relax.hpp"

namespace erythro::studies {

// Axial diameter |x_max(N+) - x_min(N-)| over the loaded vertices, and transverse diameter
// 2 max sqrt(y^2 + z^2) about the centre of mass (paper, Figs. 6-8), in um. N+ and N- are told
// apart by the sign of the loads' x force. Beside the paper's D_T, the width as the experiment
// sees it: the cell's projected width perpendicular to the stretch in the image plane. The cell
// lies flat, its disc axis along the microscope's optical axis; the loads leave the rotation
// about x free, so that axis is the cell's own, the smaller principal axis of its junctions'
// (y, z) second moments, and the width is the extent along the larger. Every comparison with
// an experiment uses the paper's D_T; the width is reported beside it.
struct Diameters {
  double axial_um = 0, transverse_um = 0, width_um = 0;
};
Diameters tweezers_diameters(const mesh::Points& x, const std::vector<core::PointLoad>& loads);
// Their derivatives along a displacement field dx (3 x N): grad(D) . dx, with the extreme
// vertices of x (the diameters are differentiable where they are unique). In um per unit of
// dx's parameter.
Diameters tweezers_diameters_derivative(const mesh::Points& x,
                                        const std::vector<core::PointLoad>& loads,
                                        const mesh::Points& dx);

// A parameter whose sensitivities the ramp reports (minimizers/sensitivity.hpp): a model
// parameter (core/parameter_derivatives.hpp) or "force", with its value, and the network's
// parameters it moves with d theta_network / d theta_flag: itself with 1 on the paper's network;
// with coarse-graining, whatever Parameters::coarse_grained moves (L0 moves p, k_surface,
// k_volume and theta0 of a network whose L0 is its mean link). Empty for the force.
struct SensitivityParameter {
  std::string name;
  double value = 0;
  std::vector<std::pair<core::ModelParameter, double>> chain;
};

// The derivative at fixed x per unit of the flag: the chain's sum of
// core::parameter_derivative, or for the force the unit loads' (`unit_loads`, per pN of the
// total force): energy -sum u . x, gradient -u.
core::ParameterDerivative flag_derivative(const core::Energy& energy, const mesh::Points& reference,
                                          const mesh::Points& x,
                                          const std::vector<core::PointLoad>& unit_loads,
                                          const SensitivityParameter& s);

// What a study's sensitivities may name: the model parameters (core/parameter_derivatives.hpp)
// and "force", the tweezers load.
std::vector<std::string> sensitivity_names();

// The parameters of `names` (model parameters or "force") at the values of `flags`, each with
// its chain: itself with 1, or with `coarse_grain` the derivatives of
// Parameters::coarse_grained(mean_link_nm) by central differences (the integer exponent is
// left alone by it).
std::vector<SensitivityParameter> sensitivity_parameters(const std::vector<std::string>& names,
                                                         const core::Parameters& flags,
                                                         bool coarse_grain, double mean_link_nm);

struct RampSettings {
  double force_max_pN = 200;
  int steps = 10;                    // load steps after F = 0, evenly spaced
  std::vector<double> snapshots_pN;  // forces at which to keep the shape and write VTK
  RelaxSettings relax;               // solver and tolerances of each step
  bool progress = true;              // one line per step on stderr
  std::string label;                 // prefix of the progress lines
  // d(axial, transverse, width)/d theta at every step that is a verified minimum, into
  // dir/sensitivities.csv (empty: none).
  std::vector<SensitivityParameter> sensitivities;
  // Where each step starts, if not at the last step's equilibrium (the first: `start`): e.g.
  // the last calibration ramp's equilibria moved along their tangents dx/dtheta. A start
  // outside the energy's domain is passed over. The grip is chosen on `start` all the same.
  const std::vector<mesh::Points>* warm_starts = nullptr;
  // Keep every step's equilibrium and its tangents dx/dtheta (RampResult::shapes, tangents).
  bool keep_shapes = false;
};

struct RampResult {
  std::vector<TweezersPoint> curve;          // force and diameters per step (no error bars)
  nlohmann::json steps;                      // per step: relax_summary + force and diameters
  std::map<double, mesh::Points> snapshots;  // shapes at the snapshot forces
  bool converged = true;                     // every step done converged
  bool interrupted = false;  // SIGINT or SIGTERM (studies/interrupt.hpp) stopped the ramp
  int resumed_steps = 0;     // steps taken from the checkpoint (--resume), not recomputed
  // With RampSettings::keep_shapes: per step, the equilibrium and, per sensitivity parameter,
  // dx/dtheta per unit of its flag (empty where the step is not a verified minimum).
  std::vector<mesh::Points> shapes;
  std::vector<std::vector<mesh::Points>> tangents;
  bool completed() const { return !interrupted; }
};

// Ramps the total force F from 0 to force_max_pN on the N+ and N- vertices (the 5% at each end
// along x of `start`), each step a quasi-static equilibrium warm-started from the last (one
// Newton solver, so its symbolic factorization serves every step). After each step, `dir`
// gets, each atomically: tweezers.csv (the steps done), at each snapshot force
// stretch_<F>pN.vtp with the force per vertex, and last the checkpoint tweezers.checkpoint
// (JSON: `fingerprint`, the steps done with their CSV rows and summaries, the shape after the last
// step and the snapshot shapes, all exact). studies::interrupted() is polled between steps and
// Newton iterations; when it turns true the step under way is dropped and the ramp returns
// with `interrupted`, its outputs and checkpoint those of the last step done. With `resume`, a
// checkpoint in `dir` (if there is one) is continued after its last step; it must have been
// written with the same `fingerprint` (the settings that
// determine the ramp; else erythro::Error naming the first key that differs).
RampResult tweezers_ramp(const mesh::Surface& start, const mesh::Points& reference,
                         const core::Parameters& params, const RampSettings& settings,
                         const std::string& dir, bool resume = false,
                         const nlohmann::json& fingerprint = nlohmann::json::object());

// The comparison with an experiment at each experimental force in the ramp's range: writes
// dir/experiment.csv and returns the JSON summary (RMS and mean relative differences, points).
nlohmann::json compare_with_experiment(const std::vector<TweezersPoint>& curve,
                                       const std::vector<TweezersPoint>& experiment,
                                       const std::string& experiment_file, const std::string& dir,
                                       bool print);

// The cross section of a closed surface by the plane through `point` with unit normal
// `normal`: the segments where the triangles cross it, in the plane's coordinates (u, v) along
// `u_axis` and normal x u_axis, measured from `point`.
using Segment = std::array<Eigen::Vector2d, 2>;
std::vector<Segment> cross_section(const mesh::Surface& surface, const Eigen::Vector3d& point,
                                   const Eigen::Vector3d& normal, const Eigen::Vector3d& u_axis);

// The three cross sections of a stretched cell through its centre of mass (the stretch axis is
// x, the disc's axis y): "xy" (side view: length and thickness, the dimple), "xz" (the outline
// seen along the disc axis) and "yz" (across the stretch axis). One CSV row per segment:
// `prefix` (the caller's leading columns), plane, u0, v0, u1, v1 (um).
void write_sections_csv(std::ostream& os, const std::string& prefix, const mesh::Surface& surface);

}  // namespace erythro::studies
