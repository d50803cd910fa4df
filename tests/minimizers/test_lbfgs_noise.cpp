// L-BFGS (minimizers/lbfgs.cpp) on a problem with a noise floor: a quadratic whose value is
// rounded to a quantum, as Eq. 1's energy is rounded in its last digits on a large cell
// (docs/validation.md, "Numerical stress tests": NLopt's energy-based line search stalls there
// while the gradient is still above tolerance). Below the floor no step lowers the value, so
// each NLopt run ends in its line search; the solver must then restart from the best point
// seen (not the last), keep one evaluation budget across its restarts, return the best point,
// and end with the reason that is true.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "minimizers/lbfgs.hpp"

using namespace erythro;
using namespace erythro::minimizers;

namespace {

// f(x) = f0 + sum_i lambda_i (x_i - m_i)^2 / 2, lambda_i from 1 to 100 (condition number 100),
// 20 "junctions" of 3 coordinates; the value rounded to a multiple of `quantum`, the gradient
// exact. Every evaluation is recorded. With f0 = 1e3 even quantum = 0 has a floor: the last
// digits of 1e3 + (a small quadratic) are rounding, as in Eq. 1 on a cell.
class NoisyQuadratic : public Problem {
 public:
  explicit NoisyQuadratic(double quantum, double f0 = 1e3)
      : quantum_(quantum), f0_(f0), lambda_(kN), minimum_(kN) {
    for (int i = 0; i < kN; ++i) {
      lambda_[i] = 1 + 99.0 * i / (kN - 1);
      minimum_[i] = std::sin(1.0 + i);
    }
  }
  int dimension() const override { return kN; }
  double value(const Eigen::VectorXd& x, Eigen::VectorXd* g) const override {
    const Eigen::VectorXd d = x - minimum_;
    double f = f0_ + 0.5 * d.dot(lambda_.cwiseProduct(d));
    if (quantum_ > 0) f = quantum_ * std::round(f / quantum_);
    if (g) *g = lambda_.cwiseProduct(d);
    points.push_back(x);
    values.push_back(f);
    return f;
  }
  bool hessian(const Eigen::VectorXd&, core::Hessian&, core::HessianKind) const override {
    return false;
  }
  // The force residual at m + e along the stiffest coordinate where the value has risen by one
  // quantum above its minimum: sqrt(2 lambda_max quantum), spread over one junction. Below it
  // the rounded values cannot tell a better point from a worse one.
  double floor_rms(double quantum) const {
    return std::sqrt(2 * lambda_.maxCoeff() * quantum) / std::sqrt(kN / 3.0);
  }

  static constexpr int kN = 60;
  mutable std::vector<Eigen::VectorXd> points;
  mutable std::vector<double> values;

 private:
  double quantum_, f0_;
  Eigen::VectorXd lambda_, minimum_;
};

// How often an evaluation was at exactly (bit for bit) the best point seen before it: the start
// of every NLopt run, since each run starts from the best point and evaluates it first.
int evaluations_at_the_best_point(const NoisyQuadratic& q) {
  int n = 0;
  double best = std::numeric_limits<double>::infinity();
  Eigen::VectorXd at;
  for (size_t k = 0; k < q.points.size(); ++k) {
    if (at.size() > 0 && (q.points[k].array() == at.array()).all()) ++n;
    if (q.values[k] < best) best = q.values[k], at = q.points[k];
  }
  return n;
}

}  // namespace

TEST(LbfgsNoiseFloor, WithoutNoiseItConvergesOnTheResidual) {
  const NoisyQuadratic q(0.0, 0.0);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(q.dimension());
  LbfgsOptions o;
  o.tolerances.residual_rms_pN = 1e-8;
  const Report r = lbfgs(q, x, o);
  EXPECT_EQ(r.stop, StopReason::residual) << r.message;
  EXPECT_LE(r.residual_rms_pN, 1e-8);
  EXPECT_EQ(r.evaluations, static_cast<int>(q.values.size()));
}

TEST(LbfgsNoiseFloor, RestartsFromTheBestPointAndSaysWhyItStopped) {
  const double quantum = 1e-6;
  const NoisyQuadratic q(quantum);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(q.dimension());
  LbfgsOptions o;
  o.tolerances.residual_rms_pN = 1e-8;  // far below the floor
  o.restarts = 3;
  const Report r = lbfgs(q, x, o);
  std::printf("[ noise floor ] %d evaluations, residual %.3g pN RMS (floor %.3g): %s\n",
              r.evaluations, r.residual_rms_pN, q.floor_rms(quantum), r.message.c_str());
  // Every run ends in the line search at the floor; after the last restart that is the reason,
  // with the residual reached in the message. Not "converged", not a solver failure.
  EXPECT_EQ(r.stop, StopReason::line_search) << r.message;
  EXPECT_FALSE(stationary(r.stop));
  EXPECT_NE(r.message.find("after 3 restarts"), std::string::npos) << r.message;
  // It got down to the floor: the residual is of the floor's size (measured 0.2 of the
  // estimate, 6.5e-4 pN), far from the start's (tens of pN) and far above the tolerance.
  EXPECT_GT(r.residual_rms_pN, 0.01 * q.floor_rms(quantum)) << r.message;
  EXPECT_LT(r.residual_rms_pN, 10 * q.floor_rms(quantum)) << r.message;
  // The start of each of the 1 + 3 runs was the best point so far (the initial evaluation of the
  // start itself counts as the first "best").
  EXPECT_EQ(evaluations_at_the_best_point(q), 4);
  // It returns the best point seen and its value, and counts every evaluation.
  ASSERT_EQ(r.evaluations, static_cast<int>(q.values.size()));
  size_t best = 0;
  for (size_t k = 1; k < q.values.size(); ++k)
    if (q.values[k] < q.values[best]) best = k;
  EXPECT_EQ(r.energy, q.values[best]);
  EXPECT_TRUE((x.array() == q.points[best].array()).all());
  // The best point is not the last one evaluated: restarting from the last would differ.
  EXPECT_FALSE((q.points.back().array() == q.points[best].array()).all());
}

TEST(LbfgsNoiseFloor, OneBudgetCoversAllRestarts) {
  const double quantum = 1e-6;
  // The evaluations the run with 3 restarts takes in all, and where its second run began (its
  // second evaluation at the best point).
  int total = 0, restart_at = 0;
  {
    const NoisyQuadratic q(quantum);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(q.dimension());
    LbfgsOptions o;
    o.tolerances.residual_rms_pN = 1e-8;
    o.restarts = 3;
    total = lbfgs(q, x, o).evaluations;
    double best = std::numeric_limits<double>::infinity();
    Eigen::VectorXd at;
    int starts = 0;
    for (size_t k = 0; k < q.points.size() && restart_at == 0; ++k) {
      if (at.size() > 0 && (q.points[k].array() == at.array()).all() && ++starts == 2)
        restart_at = static_cast<int>(k);
      if (q.values[k] < best) best = q.values[k], at = q.points[k];
    }
  }
  ASSERT_GT(restart_at, 0);
  ASSERT_GT(total, restart_at + 10);
  // A budget that ends after the first restart: the count goes on across it (a fresh budget
  // per run would let all four runs finish, `total` evaluations), and the stop reason says so.
  const int budget = (restart_at + total) / 2;
  const NoisyQuadratic q(quantum);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(q.dimension());
  LbfgsOptions o;
  o.tolerances.residual_rms_pN = 1e-8;
  o.tolerances.max_iterations = budget;
  o.restarts = 3;
  const Report r = lbfgs(q, x, o);
  EXPECT_EQ(r.stop, StopReason::max_iterations) << r.message;
  EXPECT_LT(static_cast<int>(q.values.size()), total);
  EXPECT_EQ(r.evaluations, static_cast<int>(q.values.size()));
  EXPECT_GE(evaluations_at_the_best_point(q), 2);  // it did restart before the budget ran out
  // Within the budget (TheBudgetIsNeverExceeded below checks it for several budgets).
  EXPECT_LE(static_cast<int>(q.values.size()), budget);
}

// NLopt checks maxeval only between line searches (75 evaluations for a budget of 67 before):
// the objective force-stops it once the evaluations reach the budget (minimizers/lbfgs.cpp).
TEST(LbfgsNoiseFloor, TheBudgetIsNeverExceeded) {
  const NoisyQuadratic q(1e-6);
  for (const int budget : {30, 50, 67, 80}) {
    q.points.clear(), q.values.clear();
    Eigen::VectorXd x = Eigen::VectorXd::Zero(q.dimension());
    LbfgsOptions o;
    o.tolerances.residual_rms_pN = 1e-8;
    o.tolerances.max_iterations = budget;
    o.restarts = 3;
    const Report r = lbfgs(q, x, o);
    EXPECT_EQ(r.stop, StopReason::max_iterations) << budget << ": " << r.message;
    EXPECT_LE(static_cast<int>(q.values.size()), budget);
  }
}
