#pragma once
// Continuation of an equilibrium branch in one parameter, the bending constant k_bend of the
// deflated cell (Eq. 17; docs/studies.md, "Stability by continuation"). Each point of a branch is
// a verified minimum solved from a predictor (the secant through the last two points, in
// ln k_bend); its lowest non-rigid Hessian eigenvalue lambda_1 is tracked with an error
// estimate. Where the branch cannot be continued, the loss of stability is located from
// lambda_1 along it: at a fold lambda_1 goes as sqrt(k - k_c) (lambda_1^2 linear in k), at a
// symmetry-breaking bifurcation linearly; both are fitted and the better one kept. Two branches'
// energies give the crossing where one becomes the lower (the paper's lambda_d).
#include <Eigen/Core>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "mesh/surface.hpp"

namespace erythro::studies {

// A state solved at parameter value k: what the continuation needs to know of it.
struct BranchPoint {
  double k = 0;  // k_bend, kBT
  mesh::Points x;
  bool minimum = false;                 // converged to a verified minimum that is a cell
  std::string shape;                    // classify_shape
  double energy = 0, energy_err = 0;    // pN nm: the total and its error estimate
  double lambda1 = 0, lambda1_err = 0;  // pN/nm: the lowest non-rigid eigenvalue and its error
  Eigen::VectorXd mode;                 // its eigenvector (unit, 3N)
  int iterations = 0;                   // Newton iterations of the solve
  nlohmann::json detail;                // what the caller reports of the state (diameters, ...)
};

// lambda_1's sign when its error is err: "positive" above +err, "negative" below -err, else
// "undecided" (the sign cannot be told at the state's accuracy).
std::string eigenvalue_sign(double lambda, double err);

// Solves for the state at k from `start` (the predictor); the caller's energy, stopping and
// measurements.
using BranchSolver = std::function<BranchPoint(double k, const mesh::Points& start)>;

struct ContinuationSettings {
  double k_end = 0;         // continue from the first point's k towards this (kBT)
  double step = 0.15;       // first step, in ln k
  double min_step = 0.005;  // a step this small that still leaves the branch: it is lost there
  double max_step = 0.3;    // in ln k
  int max_points = 40;      // points on the branch, the first included
  // A solve stays on the branch if it is a verified minimum that moved from the predictor by
  // at most max_jump times the RMS vertex displacement the last step made (scaled to the
  // step): a jump to another state moves the shape far more. Its shape class may change along
  // the branch (Branch::shape_changes).
  double max_jump = 4.0;
  bool progress = false;  // one line per solve on stderr
};

// Where the shape class changes along a branch, between two of its points.
struct ShapeChange {
  double k_before, k_after;
  std::string from, to;
};

struct Branch {
  std::string shape;                // the shape class it starts in (its name)
  std::vector<BranchPoint> points;  // in the order solved: k monotonic
  bool reached_end = false;         // got to k_end
  // The first k the branch could not be continued to by a step of min_step, and what the solve
  // there found instead.
  std::optional<double> k_lost;
  std::string lost_to;
  int solves = 0;  // every solve, rejected ones included
  std::vector<ShapeChange> shape_changes;
};

// Continues `start` (a verified minimum) towards settings.k_end. Steps grow by 1.5 after an
// easy solve (at most 6 Newton iterations) and halve after one that left the branch.
Branch continue_branch(const BranchSolver& solve, BranchPoint start,
                       const ContinuationSettings& settings);

// A located threshold in k_bend (kBT).
struct Threshold {
  bool found = false;
  double k = std::numeric_limits<double>::quiet_NaN();
  double error = std::numeric_limits<double>::quiet_NaN();  // one standard deviation
  // "fold" (lambda_1^2 linear in k), "linear", "energy" for a crossing, "shape" for a
  // transition along a branch
  std::string law;
  double bracket_lo = std::numeric_limits<double>::quiet_NaN();
  double bracket_hi = std::numeric_limits<double>::quiet_NaN();
  int points = 0;    // fitted or bracketing points
  std::string note;  // how it was found, or why not
};

// Where the branch loses stability: the fits of lambda_1 over its last 3 points towards
// k_lost, weighted by lambda_1's error; the law with the smaller chi^2 per
// degree of freedom is kept, and when the two are within a factor 2 of each other half their
// difference enters the error. Not found if the branch reached its end, has fewer than 3
// points, or the extrapolated k_c falls outside the last step beyond k_lost.
Threshold stability_loss(const Branch& branch);

// Where E_a - E_b changes sign over the k both branches cover: bracketed between points
// (each branch's energy interpolated linearly in ln k at the other's points), then refined by
// secant steps in ln k with both solved there (from the nearest point), to |d ln k| < 1e-3 or 6
// steps. The error: the energies' error estimates over the slope of E_a - E_b, and the last
// secant step.
Threshold energy_crossing(const Branch& a, const Branch& b, const BranchSolver& solve_a,
                          const BranchSolver& solve_b, bool progress = false);

// Where the branch's shape class changes from `from` to `to` (the first such change): the k
// where the dimple asymmetry along the branch passes `level` (classify_shape's 0.5), bracketed
// by the two points around the change and refined by secant steps in ln k with the state
// solved there from the nearer point, to |d ln k| < 1e-3 or 6 steps. A transition along a
// branch, with lambda_1 staying positive, is a change of shape without a loss of stability.
Threshold shape_transition(const Branch& b, const BranchSolver& solve, const std::string& from,
                           const std::string& to, double level = 0.5);

nlohmann::json to_json(const Branch& b);
nlohmann::json to_json(const Threshold& t);

}  // namespace erythro::studies
