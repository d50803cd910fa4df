// The continuation of a branch in k_bend and the thresholds located from it
// (studies/continuation.hpp), on branches whose answers are known in closed form: a fold where
// lambda_1 = c sqrt(k - k_c), a symmetry-breaking loss where lambda_1 = a (k - k_c), a branch
// that stays stable, one left by a jump, and two energies that cross at a known k.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/units.hpp"
#include "studies/continuation.hpp"
#include "studies/deflation.hpp"
#include "tests/temp_path.hpp"

namespace erythro::studies {
namespace {

// A one-vertex "shape" that moves with ln k (so the secant predictor is exact), a verified
// minimum where `exists(k)`, with lambda_1 = lambda(k) and the energy e(k).
template <class Exists, class Lambda, class Energy>
BranchSolver toy(Exists exists, Lambda lambda, Energy e, double lambda_err = 1e-9) {
  return [=](double k, const mesh::Points&) {
    BranchPoint p;
    p.k = k;
    p.x = mesh::Points::Zero(3, 1);
    p.x(0, 0) = 100 * std::log(k);
    p.minimum = exists(k);
    p.shape = "discocyte";
    p.energy = e(k);
    p.lambda1 = p.minimum ? lambda(k) : -1e-6;
    p.lambda1_err = lambda_err;
    p.iterations = 5;
    return p;
  };
}

ContinuationSettings down_to(double k_end) {
  ContinuationSettings s;
  s.k_end = k_end;
  return s;
}

TEST(Continuation, SignOfAnEigenvalueCarriesItsError) {
  EXPECT_EQ(eigenvalue_sign(2e-7, 1e-7), "positive");
  EXPECT_EQ(eigenvalue_sign(-2e-7, 1e-7), "negative");
  EXPECT_EQ(eigenvalue_sign(5e-8, 1e-7), "undecided");
  EXPECT_EQ(eigenvalue_sign(-5e-8, 1e-7), "undecided");
}

TEST(Continuation, FoldIsLocatedFromTheSquareRootLaw) {
  const double kc = 1600, c = 1e-7;
  const BranchSolver solve =
      toy([=](double k) { return k >= kc; }, [=](double k) { return c * std::sqrt(k - kc); },
          [](double k) { return 1e6 + 10 * k; });
  const Branch b = continue_branch(solve, solve(4000, {}), down_to(69));
  ASSERT_TRUE(b.k_lost.has_value());
  EXPECT_FALSE(b.reached_end);
  // Lost within the smallest step (0.5% in k) below the last point, which is above k_c.
  EXPECT_GE(b.points.back().k, kc);
  EXPECT_LT(*b.k_lost, kc);
  EXPECT_GT(*b.k_lost, b.points.back().k * std::exp(-0.005) * (1 - 1e-9));
  const Threshold t = stability_loss(b);
  ASSERT_TRUE(t.found) << t.note;
  EXPECT_EQ(t.law, "fold");
  EXPECT_NEAR(t.k, kc, 1e-6 * kc);  // lambda^2 is exactly linear in k
  EXPECT_LT(t.error, 1e-3 * kc);
  EXPECT_LE(t.bracket_lo, kc);
  EXPECT_GE(t.bracket_hi, kc);
}

TEST(Continuation, SymmetryBreakingIsLocatedFromTheLinearLaw) {
  const double kc = 900, a = 2e-9;
  const BranchSolver solve =
      toy([=](double k) { return k >= kc; }, [=](double k) { return a * (k - kc); },
          [](double k) { return 1e6 - 3 * k; });
  const Branch b = continue_branch(solve, solve(3000, {}), down_to(100));
  const Threshold t = stability_loss(b);
  ASSERT_TRUE(t.found) << t.note;
  EXPECT_EQ(t.law, "linear");
  EXPECT_NEAR(t.k, kc, 1e-6 * kc);
}

TEST(Continuation, StableBranchReachesItsEndAndHasNoThreshold) {
  const BranchSolver solve = toy([](double) { return true; }, [](double k) { return 1e-9 * k; },
                                 [](double k) { return k; });
  const Branch b = continue_branch(solve, solve(4000, {}), down_to(69));
  EXPECT_TRUE(b.reached_end);
  EXPECT_DOUBLE_EQ(b.points.back().k, 69);
  // Steps grow by 1.5 from 0.15 to 0.3 in ln k: ln(4000/69) = 4.06 takes about 15 steps.
  EXPECT_LE(b.points.size(), 18u);
  EXPECT_GE(b.points.size(), 12u);
  EXPECT_FALSE(stability_loss(b).found);
}

TEST(Continuation, JumpToAnotherStateEndsTheBranchWithoutAStabilityLoss) {
  // Below 1000 kBT the solver lands on a state 10 um away, a minimum with a finite lambda_1:
  // the branch ends there, but lambda_1 (constant) says it did not lose stability.
  const BranchSolver base =
      toy([](double) { return true; }, [](double) { return 1e-6; }, [](double k) { return k; });
  const BranchSolver solve = [=](double k, const mesh::Points& x0) {
    BranchPoint p = base(k, x0);
    if (k < 1000) p.x(1, 0) = 1e4, p.shape = "stomatocyte";
    return p;
  };
  const Branch b = continue_branch(solve, solve(4000, {}), down_to(69));
  ASSERT_TRUE(b.k_lost.has_value());
  EXPECT_LT(*b.k_lost, 1000);
  EXPECT_GT(*b.k_lost, 1000 * std::exp(-0.0051));
  EXPECT_EQ(b.lost_to, "stomatocyte");
  EXPECT_FALSE(stability_loss(b).found);
}

TEST(Continuation, EnergyCrossingIsRefinedToWhereTheEnergiesMeet) {
  // E_a - E_b = 50 ln(k / 1234.5): the crossing at 1234.5 kBT.
  const double kg = 1234.5;
  const auto always = [](double) { return true; };
  const auto lam = [](double) { return 1e-6; };
  const BranchSolver a = toy(always, lam, [](double k) { return 3e6 + 80 * std::log(k); });
  const BranchSolver b =
      toy(always, lam, [=](double k) { return 3e6 + 80 * std::log(k) - 50 * std::log(k / kg); });
  const Branch ba = continue_branch(a, a(4000, {}), down_to(300));
  ContinuationSettings up = down_to(2500);
  const Branch bb = continue_branch(b, b(100, {}), up);
  const Threshold t = energy_crossing(ba, bb, a, b);
  ASSERT_TRUE(t.found) << t.note;
  EXPECT_EQ(t.law, "energy");
  EXPECT_NEAR(t.k, kg, 1e-3 * kg);
  EXPECT_LE(t.bracket_lo, kg);
  EXPECT_GE(t.bracket_hi, kg);
  // No crossing where the sign does not change: b shifted down by 1000 pN nm.
  const BranchSolver low = toy(always, lam, [=](double k) { return 3e6 + 80 * std::log(k) - 1e3; });
  const Branch bl = continue_branch(low, low(100, {}), up);
  const Threshold none = energy_crossing(ba, bl, a, low);
  EXPECT_FALSE(none.found);
  EXPECT_NE(none.note.find("keeps its sign"), std::string::npos) << none.note;
}

}  // namespace
}  // namespace erythro::studies

namespace erythro::studies {
namespace {

// Eq. 17 on the deflation study itself, on a 500-vertex sphere network (issue: deflation
// stability by continuation): deflated to 65% at k_bend = 69 and 4000 kBT, the discocyte branch
// followed down from the 4000 kBT disc loses stability at a fold (lambda_1 -> 0 as
// sqrt(k - k_c)) near 2290 kBT on this network; lambda at the threshold is recomputed from closed
// forms.
TEST(DeflationContinuation, DiscBranchFoldOnASmallNetwork) {
  DeflateStudy study;
  study.network.level = 3;
  study.network.vertices = 500;
  study.network.shape = "sphere";
  study.settings.k_bend_kBT = {69, 4000};
  study.settings.inplane_scaled_k_bend_kBT = {};
  study.settings.eigenvalues = 2;
  study.settings.plot = false;
  const nlohmann::json j = run_deflate(study, test_support::temp_path("deflate500"), true);
  // The deflated sphere (the first branch of each case) is the paper's cup at 69 kBT (Fig. 5)
  // and its disc at 4000 kBT. (The ground state at 69 kBT on this coarse network is the
  // biconcave start, a disc 2,000 pN nm lower; on the 7,168-vertex network it is the cup, as
  // in the paper: docs/studies.md.)
  ASSERT_EQ(j["cases"].size(), 2u);
  EXPECT_EQ(j["cases"][0]["branches"][0]["branch"], "deflation");
  EXPECT_EQ(j["cases"][0]["branches"][0]["shape"], "stomatocyte");
  EXPECT_EQ(j["cases"][1]["branches"][0]["shape"], "discocyte");
  EXPECT_EQ(j["cases"][1]["shape"], "discocyte");
  const nlohmann::json& c = j["critical_eq17"];
  const nlohmann::json& disc = c["branches"]["discocyte"];
  const nlohmann::json& pts = disc["points"];
  ASSERT_GE(pts.size(), 5u);
  EXPECT_EQ(pts[0]["k_bend_kBT"].get<double>(), 4000.0);
  // Every point a minimum whose lowest eigenvalue is positive beyond its error.
  for (const auto& p : pts) EXPECT_EQ(p["lambda1_sign"], "positive") << p.dump();
  // lambda_1 goes to zero along the branch: the last point's is under a tenth of the first's.
  EXPECT_LT(pts.back()["lambda1_pN_per_nm"].get<double>(),
            0.1 * pts[0]["lambda1_pN_per_nm"].get<double>());
  const nlohmann::json& t = c["stability_loss"];
  ASSERT_TRUE(t["found"].get<bool>()) << t.dump();
  EXPECT_EQ(t["law"], "fold") << t["note"];
  const double k = t["k_bend_kBT"].get<double>(), lo = t["bracket_kBT"][0].get<double>(),
               hi = t["bracket_kBT"][1].get<double>();
  // The bracket: the last point on the branch and the first step of 0.5% beyond it.
  EXPECT_LE(hi / lo, std::exp(0.005) * (1 + 1e-9));
  EXPECT_GE(k, lo * 0.999);
  EXPECT_LE(k, hi * 1.001);
  EXPECT_GT(k, 1500);
  EXPECT_LT(k, 3000);
  EXPECT_LT(t["error_kBT"].get<double>(), 0.01 * k);
  // lambda = kappa / (mu A) from closed forms: kappa = k_bend kBT / (2 sqrt 3) (theta0 = 0), the
  // deflation set's mu = (sqrt 3 / 4)(3 V'(L0) / L0 + V''(L0)) (coarse-graining keeps it), and
  // A the sphere's 134.1 um^2.
  const double p = 0.075 * 75, lmax = 3.17 * 75, x = 1 / 3.17;
  const double tension = core::units::kBT / p * (0.25 / ((1 - x) * (1 - x)) - 0.25 + x);
  const double stiffness = core::units::kBT / (p * lmax) * (0.5 / std::pow(1 - x, 3) + 1);
  const double mu = std::sqrt(3.0) / 4 * (3 * tension / 75 + stiffness);  // pN/nm
  const double lambda = k * core::units::kBT / (2 * std::sqrt(3.0)) / (mu * 134.1e6);
  EXPECT_NEAR(t["lambda_closed_form_mu"].get<double>() / lambda, 1.0, 1e-6);
  // With the network's own mu (its per-link references): within 10% of the closed form's.
  const double ratio =
      c["mu_network_uN_per_m"].get<double>() / c["mu_closed_form_uN_per_m"].get<double>();
  EXPECT_GT(ratio, 0.9);
  EXPECT_LT(ratio, 1.1);
  EXPECT_NEAR(t["lambda"].get<double>() * ratio / t["lambda_closed_form_mu"].get<double>(), 1.0,
              1e-9);
}

}  // namespace
}  // namespace erythro::studies
