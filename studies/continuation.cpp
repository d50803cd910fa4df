#include "studies/continuation.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>

namespace erythro::studies {

std::string eigenvalue_sign(double lambda, double err) {
  if (lambda > err) return "positive";
  if (lambda < -err) return "negative";
  return "undecided";
}

namespace {

double rms_displacement(const mesh::Points& a, const mesh::Points& b) {
  return std::sqrt((a - b).colwise().squaredNorm().mean());
}

// The secant predictor in ln k: the last point moved on as the last step moved it.
mesh::Points predict(const std::vector<BranchPoint>& pts, double ln_k) {
  const BranchPoint& last = pts.back();
  if (pts.size() < 2) return last.x;
  const BranchPoint& prev = pts[pts.size() - 2];
  const double t = (ln_k - std::log(last.k)) / (std::log(last.k) - std::log(prev.k));
  return last.x + t * (last.x - prev.x);
}

void say(bool on, const std::string& shape, const BranchPoint& p, const char* verdict) {
  if (!on) return;
  std::fprintf(stderr,
               "deflate: continuation %-11s k_bend %9.3f kBT  %-11s E %.10e pN nm  lambda_1 "
               "%+.3e +- %.1e pN/nm  %s\n",
               shape.c_str(), p.k, p.shape.c_str(), p.energy, p.lambda1, p.lambda1_err, verdict);
}

// Weighted least squares y = a k + b; returns (k_c = -b/a, its standard deviation, chi^2/dof).
struct LineFit {
  double k_c, sigma, chi2_dof;
};
LineFit fit_zero(const std::vector<double>& k, const std::vector<double>& y,
                 const std::vector<double>& sigma) {
  const int n = static_cast<int>(k.size());
  Eigen::MatrixXd A(n, 2);
  Eigen::VectorXd w(n), Y(n);
  for (int i = 0; i < n; ++i) {
    A(i, 0) = k[i], A(i, 1) = 1;
    w[i] = 1 / (sigma[i] * sigma[i]);
    Y[i] = y[i];
  }
  const Eigen::Matrix2d N = A.transpose() * w.asDiagonal() * A;
  const Eigen::Vector2d c = N.ldlt().solve(A.transpose() * w.asDiagonal() * Y);
  const double chi2 = ((A * c - Y).array().square() * w.array()).sum();
  const double dof = std::max(1, n - 2);
  // Misfit beyond the errors widens the covariance (Birge ratio).
  const Eigen::Matrix2d C = N.inverse() * std::max(1.0, chi2 / dof);
  const double a = c[0], b = c[1];
  const Eigen::Vector2d J(b / (a * a), -1 / a);  // d(-b/a)/d(a, b)
  return {-b / a, std::sqrt(J.dot(C * J)), chi2 / dof};
}

// The energies of a branch at ln k by linear interpolation between its points (nullopt
// outside them).
std::optional<double> energy_at(const Branch& b, double k) {
  for (size_t i = 0; i + 1 < b.points.size(); ++i) {
    const double k0 = b.points[i].k, k1 = b.points[i + 1].k;
    if ((k - k0) * (k - k1) > 0) continue;
    const double t = (std::log(k) - std::log(k0)) / (std::log(k1) - std::log(k0));
    return b.points[i].energy + t * (b.points[i + 1].energy - b.points[i].energy);
  }
  if (b.points.size() == 1 && b.points[0].k == k) return b.points[0].energy;
  return std::nullopt;
}

const BranchPoint& nearest(const Branch& b, double k) {
  const BranchPoint* best = &b.points.front();
  for (const BranchPoint& p : b.points)
    if (std::abs(std::log(p.k / k)) < std::abs(std::log(best->k / k))) best = &p;
  return *best;
}

}  // namespace

Branch continue_branch(const BranchSolver& solve, BranchPoint start,
                       const ContinuationSettings& s) {
  Branch b;
  b.shape = start.shape;
  const double dir = s.k_end < start.k ? -1 : 1;
  say(s.progress, b.shape, start, "start");
  b.points.push_back(std::move(start));
  double step = s.step;
  while (static_cast<int>(b.points.size()) < s.max_points) {
    const double ln_last = std::log(b.points.back().k), ln_end = std::log(s.k_end);
    if (dir * (ln_end - ln_last) <= 1e-12) {
      b.reached_end = true;
      break;
    }
    const double ln_k =
        dir > 0 ? std::min(ln_last + step, ln_end) : std::max(ln_last - step, ln_end);
    const mesh::Points x0 = predict(b.points, ln_k);
    BranchPoint p = solve(std::exp(ln_k), x0);
    ++b.solves;
    // How far the last accepted step moved the shape, scaled to this step: the jump bound.
    bool near = true;
    if (b.points.size() >= 2) {
      const BranchPoint& q = b.points[b.points.size() - 2];
      const double moved = rms_displacement(b.points.back().x, q.x) * std::abs(ln_k - ln_last) /
                           std::abs(ln_last - std::log(q.k));
      near = rms_displacement(p.x, x0) <= s.max_jump * std::max(moved, 1e-3);
    }
    // The shape class is a label along the branch, not a condition for it: a disc can turn
    // into a cup continuously (its dimple asymmetry passing 0.5) without losing stability.
    const bool on_branch = p.minimum && near;
    say(s.progress, b.shape, p,
        on_branch ? "on the branch"
                  : (!p.minimum ? "not a minimum: smaller step" : "jumped: smaller step"));
    if (on_branch) {
      if (p.shape != b.points.back().shape)
        b.shape_changes.push_back({b.points.back().k, p.k, b.points.back().shape, p.shape});
      b.points.push_back(std::move(p));
      if (b.points.back().iterations <= 6) step = std::min(1.5 * step, s.max_step);
      continue;
    }
    if (step <= s.min_step * (1 + 1e-9)) {
      b.k_lost = std::exp(ln_k);
      b.lost_to = !p.minimum ? "no verified minimum" : p.shape;
      break;
    }
    step = std::max(step / 2, s.min_step);
  }
  return b;
}

Threshold stability_loss(const Branch& b) {
  Threshold t;
  t.law = "fold";
  if (b.reached_end || !b.k_lost) {
    t.note = b.reached_end ? "the branch stays a minimum over the whole range"
                           : "the branch ended at its point limit";
    return t;
  }
  // The last 3 points: nearest the end, where lambda_1 follows the asymptotic law (further
  // out it need not: another mode, or the law's next order).
  const size_t n = std::min<size_t>(3, b.points.size());
  if (n < 3) {
    t.note = "fewer than 3 points on the branch";
    return t;
  }
  std::vector<double> k, y_fold, s_fold, y_lin, s_lin;
  for (size_t i = b.points.size() - n; i < b.points.size(); ++i) {
    const BranchPoint& p = b.points[i];
    const double err = std::max(p.lambda1_err, 1e-6 * std::abs(p.lambda1) + 1e-300);
    k.push_back(p.k);
    y_lin.push_back(p.lambda1), s_lin.push_back(err);
    y_fold.push_back(p.lambda1 * p.lambda1), s_fold.push_back(2 * std::abs(p.lambda1) * err);
  }
  const LineFit fold = fit_zero(k, y_fold, s_fold), lin = fit_zero(k, y_lin, s_lin);
  const bool fold_better = fold.chi2_dof <= lin.chi2_dof;
  const LineFit& best = fold_better ? fold : lin;
  const LineFit& other = fold_better ? lin : fold;
  t.law = fold_better ? "fold" : "linear";
  t.k = best.k_c;
  t.error = best.sigma;
  const double ratio = other.chi2_dof / std::max(best.chi2_dof, 1e-300);
  if (ratio < 2) t.error = std::hypot(t.error, 0.5 * (other.k_c - best.k_c));
  t.points = static_cast<int>(n);
  const double k_last = b.points.back().k, k_lost = *b.k_lost;
  t.bracket_lo = std::min(k_last, k_lost), t.bracket_hi = std::max(k_last, k_lost);
  // The fit must land near the end of the branch: between the last point and a step beyond
  // where it was lost.
  const double beyond = k_lost * (k_lost / k_last);
  const bool inside = std::isfinite(t.k) && (t.k - k_last) * (t.k - beyond) <= 0;
  char note[320];
  std::snprintf(note, sizeof note,
                "lambda_1 over the last %d points fitted as %s (chi2/dof %.3g; the other law "
                "%.3g, k_c %.6g kBT); the branch was lost between %.6g and %.6g kBT",
                t.points, fold_better ? "a fold, lambda_1^2 linear in k" : "linear in k",
                best.chi2_dof, other.chi2_dof, other.k_c, t.bracket_lo, t.bracket_hi);
  t.note = note;
  if (!inside) {
    t.note +=
        "; the extrapolation falls outside that: lambda_1 does not go to zero there (the "
        "branch was left by a jump, not by a loss of stability)";
    return t;
  }
  t.found = true;
  return t;
}

Threshold energy_crossing(const Branch& a, const Branch& b, const BranchSolver& solve_a,
                          const BranchSolver& solve_b, bool progress) {
  Threshold t;
  t.law = "energy";
  // E_a - E_b at every point of either branch where the other is defined, in ascending k.
  std::vector<std::pair<double, double>> d;
  for (const Branch* br : {&a, &b})
    for (const BranchPoint& p : br->points) {
      const std::optional<double> ea = br == &a ? p.energy : energy_at(a, p.k);
      const std::optional<double> eb = br == &b ? p.energy : energy_at(b, p.k);
      if (ea && eb) d.emplace_back(p.k, *ea - *eb);
    }
  std::sort(d.begin(), d.end());
  if (d.empty()) {
    t.note = "the branches do not coexist at any k_bend";
    return t;
  }
  size_t i = 0;
  while (i + 1 < d.size() && (d[i].second > 0) == (d[i + 1].second > 0)) ++i;
  if (i + 1 >= d.size()) {
    char note[200];
    std::snprintf(note, sizeof note,
                  "E_%s - E_%s keeps its sign (%+.4g to %+.4g pN nm) where both exist, %.6g to "
                  "%.6g kBT",
                  a.shape.c_str(), b.shape.c_str(), d.front().second, d.back().second,
                  d.front().first, d.back().first);
    t.note = note;
    return t;
  }
  double k0 = d[i].first, k1 = d[i + 1].first, f0 = d[i].second, f1 = d[i + 1].second;
  double k = k0, err_e = 0, last_step = std::abs(std::log(k1 / k0));
  int steps = 0;
  for (; steps < 6 && last_step > 1e-3; ++steps) {
    // Secant (regula falsi) in ln k on the bracket.
    const double ln_k = std::log(k0) + (std::log(k1) - std::log(k0)) * f0 / (f0 - f1);
    const BranchPoint pa = solve_a(std::exp(ln_k), nearest(a, std::exp(ln_k)).x);
    const BranchPoint pb = solve_b(std::exp(ln_k), nearest(b, std::exp(ln_k)).x);
    if (!(pa.minimum && pb.minimum)) {
      t.note = "refinement stopped: a branch could not be solved at k_bend " +
               std::to_string(std::exp(ln_k)) + " kBT; ";
      break;
    }
    const double f = pa.energy - pb.energy;
    err_e = pa.energy_err + pb.energy_err;
    if (progress)
      std::fprintf(stderr, "deflate: energy crossing: k_bend %.4f kBT: E_%s - E_%s = %+.6g pN nm\n",
                   std::exp(ln_k), a.shape.c_str(), b.shape.c_str(), f);
    last_step = std::abs(ln_k - std::log(k));
    k = std::exp(ln_k);
    if ((f > 0) == (f0 > 0))
      k0 = k, f0 = f;
    else
      k1 = k, f1 = f;
  }
  // The root of the secant through the bracket's ends, and its error: the energies' error
  // estimates over the slope, and the size of the last secant step.
  const double ln_c = std::log(k0) + (std::log(k1) - std::log(k0)) * f0 / (f0 - f1);
  const double slope = (f1 - f0) / (k1 - k0);  // pN nm per kBT
  t.k = std::exp(ln_c);
  t.error = std::hypot(err_e / std::abs(slope), t.k * last_step);
  t.bracket_lo = std::min(k0, k1), t.bracket_hi = std::max(k0, k1);
  t.points = steps;
  t.found = true;
  char note[200];
  std::snprintf(note, sizeof note,
                "E_%s - E_%s changes sign between %.6g and %.6g kBT (%d secant steps with both "
                "branches solved); d(E_%s - E_%s)/dk = %.4g pN nm per kBT",
                a.shape.c_str(), b.shape.c_str(), t.bracket_lo, t.bracket_hi, steps,
                a.shape.c_str(), b.shape.c_str(), slope);
  t.note += note;
  return t;
}

Threshold shape_transition(const Branch& b, const BranchSolver& solve, const std::string& from,
                           const std::string& to, double level) {
  Threshold t;
  t.law = "shape";
  const ShapeChange* c = nullptr;
  for (const ShapeChange& s : b.shape_changes)
    if (s.from == from && s.to == to) {
      c = &s;
      break;
    }
  if (!c) {
    t.note = "the branch does not change from " + from + " to " + to;
    return t;
  }
  auto asymmetry = [&](const BranchPoint& p) {
    return p.detail.value("dimple_asymmetry", std::numeric_limits<double>::quiet_NaN()) - level;
  };
  auto point_at = [&](double k) -> const BranchPoint& {
    for (const BranchPoint& p : b.points)
      if (p.k == k) return p;
    return b.points.front();
  };
  const BranchPoint& p0 = point_at(c->k_before);
  const BranchPoint& p1 = point_at(c->k_after);
  double k0 = p0.k, k1 = p1.k, f0 = asymmetry(p0), f1 = asymmetry(p1);
  mesh::Points x0 = p0.x, x1 = p1.x;
  double last_step = std::abs(std::log(k1 / k0));
  int steps = 0;
  for (; steps < 6 && last_step > 1e-3 && (f0 > 0) != (f1 > 0); ++steps) {
    const double ln_k = std::log(k0) + (std::log(k1) - std::log(k0)) * f0 / (f0 - f1);
    const bool nearer0 = std::abs(ln_k - std::log(k0)) < std::abs(ln_k - std::log(k1));
    const BranchPoint p = solve(std::exp(ln_k), nearer0 ? x0 : x1);
    if (!p.minimum) {
      t.note = "refinement stopped: no minimum at k_bend " + std::to_string(p.k) + " kBT; ";
      break;
    }
    const double f = asymmetry(p);
    last_step = std::min(std::abs(ln_k - std::log(k0)), std::abs(ln_k - std::log(k1)));
    if ((f > 0) == (f0 > 0))
      k0 = p.k, f0 = f, x0 = p.x;
    else
      k1 = p.k, f1 = f, x1 = p.x;
  }
  const double ln_c = std::log(k0) + (std::log(k1) - std::log(k0)) * f0 / (f0 - f1);
  t.k = std::exp(ln_c);
  // The bracket's remaining width after the secant steps, as one standard deviation.
  t.error = std::abs(k1 - k0) / 2;
  t.bracket_lo = std::min(k0, k1), t.bracket_hi = std::max(k0, k1);
  t.points = steps;
  t.found = std::isfinite(t.k);
  char note[240];
  std::snprintf(note, sizeof note,
                "the dimple asymmetry along the branch passes %.2g between %.6g and %.6g kBT "
                "(%d secant steps): %s to %s without a loss of stability where lambda_1 stays "
                "positive",
                level, t.bracket_lo, t.bracket_hi, steps, from.c_str(), to.c_str());
  t.note += note;
  return t;
}

nlohmann::json to_json(const Branch& b) {
  nlohmann::json pts = nlohmann::json::array();
  for (size_t i = 0; i < b.points.size(); ++i) {
    const BranchPoint& p = b.points[i];
    nlohmann::json j = {{"k_bend_kBT", p.k},
                        {"shape", p.shape},
                        {"energy_pN_nm", p.energy},
                        {"energy_err_pN_nm", p.energy_err},
                        {"lambda1_pN_per_nm", p.lambda1},
                        {"lambda1_err_pN_per_nm", p.lambda1_err},
                        {"lambda1_sign", eigenvalue_sign(p.lambda1, p.lambda1_err)},
                        {"iterations", p.iterations}};
    // How much of the lowest mode is the previous point's: 1 while one mode goes soft.
    if (i > 0 && p.mode.size() && b.points[i - 1].mode.size() == p.mode.size())
      j["mode_overlap"] = std::abs(p.mode.dot(b.points[i - 1].mode));
    j.update(p.detail);
    pts.push_back(j);
  }
  nlohmann::json j = {
      {"shape", b.shape}, {"points", pts}, {"reached_end", b.reached_end}, {"solves", b.solves}};
  if (b.k_lost) j["lost_at_k_bend_kBT"] = *b.k_lost, j["lost_to"] = b.lost_to;
  nlohmann::json changes = nlohmann::json::array();
  for (const ShapeChange& c : b.shape_changes)
    changes.push_back(
        {{"between_k_bend_kBT", {c.k_before, c.k_after}}, {"from", c.from}, {"to", c.to}});
  j["shape_changes"] = changes;
  return j;
}

nlohmann::json to_json(const Threshold& t) {
  nlohmann::json j = {{"found", t.found}, {"law", t.law}, {"note", t.note}};
  if (std::isfinite(t.k)) j["k_bend_kBT"] = t.k, j["error_kBT"] = t.error;
  if (std::isfinite(t.bracket_lo)) j["bracket_kBT"] = {t.bracket_lo, t.bracket_hi};
  return j;
}

}  // namespace erythro::studies
