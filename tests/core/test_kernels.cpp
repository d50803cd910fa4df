// Element kernels against finite differences and against the paper's formulas.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <type_traits>
#include <utility>
#include <vector>

#include "base/error.hpp"
#include "core/kernels.hpp"
#include "core/units.hpp"

namespace k = erythro::core::kernels;
using k::Vec3;

namespace {
Vec3 random_vec(std::mt19937_64& rng, double s) {
  std::uniform_real_distribution<double> u(-s, s);
  return {u(rng), u(rng), u(rng)};
}

// Central difference of f() with respect to the coordinate q, which is restored afterwards.
// (The result is evaluated here: an Eigen expression would outlive plus and minus.)
template <class F>
auto central_difference(double& q, double h, F&& f) {
  using Result = std::decay_t<decltype(f())>;
  const double keep = q;
  q = keep + h;
  const Result plus = f();
  q = keep - h;
  const Result minus = f();
  q = keep;
  return Result((plus - minus) / (2 * h));
}
}  // namespace

TEST(Units, KBTat300K) {
  EXPECT_NEAR(erythro::core::units::kBT, 4.141947, 1e-6);
}

TEST(Wlc, TensionIsDerivativeAndMinusMarkoSiggiaForce) {
  const double kBT = erythro::core::units::kBT, p = 7.5, lmax = 237.75;
  const k::Wlc w{kBT / p, lmax};
  for (double L : {1.0, 30.0, 75.0, 150.0, 230.0}) {
    const double h = 1e-5 * L;
    EXPECT_NEAR(w.tension(L), (w.energy(L + h) - w.energy(L - h)) / (2 * h),
                1e-6 * std::abs(w.tension(L)) + 1e-9);
    EXPECT_NEAR(w.stiffness(L), (w.tension(L + h) - w.tension(L - h)) / (2 * h),
                1e-6 * w.stiffness(L));
    // Eq. 8: f_WLC = -kBT/p [1/(4(1-x)^2) - 1/4 + x] = -dV/dL.
    const double x = L / lmax;
    EXPECT_NEAR(-w.tension(L), -kBT / p * (0.25 / ((1 - x) * (1 - x)) - 0.25 + x), 1e-12);
  }
  // Eq. 10: V ~ 3 kBT Lmax / (4p) x^2 for small x.
  const double x = 1e-4;
  EXPECT_NEAR(w.energy(x * lmax) / (0.75 * kBT * lmax / p * x * x), 1.0, 1e-3);
}

TEST(Wlc, LinkOutsideDomainIsRejected) {
  const k::Wlc w{1.0, 10.0};
  double v;
  Vec3 g;
  EXPECT_TRUE(k::link(w, Vec3(0, 0, 0), Vec3(9.99, 0, 0), v, g));
  EXPECT_FALSE(k::link(w, Vec3(0, 0, 0), Vec3(10, 0, 0), v, g));
  EXPECT_FALSE(k::link(w, Vec3(0, 0, 0), Vec3(20, 0, 0), v, g));
}

TEST(Plaquette, AreaGradientMatchesFiniteDifferences) {
  std::mt19937_64 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    std::array<Vec3, 3> x = {random_vec(rng, 1), random_vec(rng, 1), random_vec(rng, 1)};
    auto area = [&] { return 0.5 * k::area_normal(x[0], x[1], x[2]).norm(); };
    const Vec3 n = k::area_normal(x[0], x[1], x[2]).normalized();
    for (int v = 0; v < 3; ++v) {
      const Vec3 g = k::area_gradient(n, x[(v + 1) % 3], x[(v + 2) % 3]);
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(g[c], central_difference(x[v][c], 1e-6, area), 1e-8);
      }
    }
  }
}

// A hinge with the link along x, apex c on the +y side and d on the -y side, heights h_c, h_d:
// negative heights fold the wings down (convex), positive up (concave).
struct Hinge4 {
  Vec3 a, b, c, d;
};
Hinge4 folded(double hc, double hd) {
  return {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.4, 1, hc), Vec3(0.6, -1, hd)};
}
k::HingeAngle angle_of(const Hinge4& h) {
  return k::hinge_angle(h.a, h.b, h.c, h.d, k::area_normal(h.a, h.b, h.c),
                        k::area_normal(h.b, h.a, h.d));
}

TEST(Hinge, SignedAngleFollowsEq5Rule) {
  // Eq. 5: sin(theta) > 0 iff (n_alpha - n_beta) . (x_alpha - x_beta) >= 0 (convex).
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int trial = 0; trial < 200; ++trial) {
    const Hinge4 h = folded(u(rng), u(rng));
    const auto ang = angle_of(h);
    const Vec3 na = k::area_normal(h.a, h.b, h.c).normalized();
    const Vec3 nb = k::area_normal(h.b, h.a, h.d).normalized();
    const Vec3 xa = (h.a + h.b + h.c) / 3, xb = (h.b + h.a + h.d) / 3;
    const double rule = (na - nb).dot(xa - xb);
    if (std::abs(rule) < 1e-9) continue;
    EXPECT_EQ(ang.sin_theta > 0, rule > 0) << "trial " << trial;
    EXPECT_NEAR(ang.sin_theta * ang.sin_theta + ang.cos_theta * ang.cos_theta, 1.0, 1e-12);
    EXPECT_NEAR(std::abs(ang.sin_theta), na.cross(nb).norm(), 1e-12);
    EXPECT_NEAR(ang.cos_theta, na.dot(nb), 1e-12);
  }
  // A symmetric roof: wings down by angle phi each give theta = 2 phi (convex).
  const double phi = 0.3;
  const Hinge4 roof{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, std::cos(phi), -std::sin(phi)),
                    Vec3(0.5, -std::cos(phi), -std::sin(phi))};
  const auto ang = angle_of(roof);
  EXPECT_NEAR(std::atan2(ang.sin_theta, ang.cos_theta), 2 * phi, 1e-12);
}

TEST(Hinge, AngleGradientMatchesFiniteDifferences) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    Hinge4 h = folded(0.8 * (rng() % 2 ? 1 : -1) * (0.1 + 0.1 * (trial % 7)), -0.3 + 0.02 * trial);
    h.a += random_vec(rng, 0.1);
    h.b += random_vec(rng, 0.1);
    h.c += random_vec(rng, 0.1);
    h.d += random_vec(rng, 0.1);
    const auto ang = angle_of(h);
    const auto g =
        k::hinge_gradient(ang, k::area_normal(h.a, h.b, h.c), k::area_normal(h.b, h.a, h.d));
    Vec3* pts[4] = {&h.a, &h.b, &h.c, &h.d};
    const Vec3 grads[4] = {g.a, g.b, g.c, g.d};
    auto theta = [&] {
      const auto a = angle_of(h);
      return std::atan2(a.sin_theta, a.cos_theta);
    };
    Vec3 sum = Vec3::Zero();
    for (int v = 0; v < 4; ++v) {
      sum += grads[v];
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(grads[v][c], central_difference((*pts[v])[c], 1e-6, theta), 1e-7)
            << "trial " << trial;
      }
    }
    EXPECT_LT(sum.norm(), 1e-12);  // translation invariance
  }
}

TEST(Hinge, BendingEnergyIsEq4) {
  const double kb = 3.0, t0 = 0.05;
  for (double theta : {-0.4, 0.0, 0.05, 0.7, 2.5}) {
    double dE;
    const double e =
        k::hinge_bending(kb, std::cos(t0), std::sin(t0), std::cos(theta), std::sin(theta), dE);
    EXPECT_NEAR(e, kb * (1 - std::cos(theta - t0)), 1e-14);
    EXPECT_NEAR(dE, kb * std::sin(theta - t0), 1e-14);
  }
}

TEST(Volume, ElementsOfATetrahedronSumToItsVolume) {
  const Vec3 p[4] = {Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 3, 0), Vec3(0, 0, 4)};
  // Outward, counter-clockwise faces.
  const int f[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  double v = 0;
  for (auto& t : f) v += k::volume_element(p[t[0]], p[t[1]], p[t[2]]);
  EXPECT_NEAR(v, 2.0 * 3.0 * 4.0 / 6.0, 1e-14);
}

// Hessian blocks against central differences of the analytic gradients (relative 1e-5).
namespace {
double rel_err(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1e-300, b.cwiseAbs().maxCoeff());
}
}  // namespace

TEST(Hessian, LinkMatchesFiniteDifferencesOfTheGradient) {
  const k::Wlc w{erythro::core::units::kBT / 7.5, 237.75};
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    Vec3 xa = random_vec(rng, 60), xb = random_vec(rng, 60);
    if ((xa - xb).norm() < 5 || (xa - xb).norm() > 230) continue;
    Eigen::Matrix3d fd;
    auto gradient = [&] {
      double v;
      Vec3 g = Vec3::Zero();
      EXPECT_TRUE(k::link(w, xa, xb, v, g));
      return g;
    };
    for (int c = 0; c < 3; ++c)
      fd.col(c) = Eigen::Vector3d(central_difference(xa[c], 1e-5, gradient));
    EXPECT_LT(rel_err(k::link_hessian(w, xa, xb), fd), 1e-5) << "trial " << trial;
  }
}

TEST(Hessian, AreaAndVolumeElementMatchFiniteDifferences) {
  std::mt19937_64 rng(6);
  for (int trial = 0; trial < 20; ++trial) {
    std::array<Vec3, 3> x = {random_vec(rng, 1), random_vec(rng, 1), random_vec(rng, 1)};
    const auto HA = k::area_hessian(x[0], x[1], x[2]);
    const auto HV = k::volume_element_hessian(x[0], x[1], x[2]);
    auto grad_area = [&](int v) {
      const Vec3 n = k::area_normal(x[0], x[1], x[2]).normalized();
      return k::area_gradient(n, x[(v + 1) % 3], x[(v + 2) % 3]);
    };
    auto grad_volume = [&](int v) { return (1.0 / 6.0) * x[(v + 1) % 3].cross(x[(v + 2) % 3]); };
    for (int kk = 0; kk < 3; ++kk)
      for (int j = 0; j < 3; ++j) {
        Eigen::Matrix3d fa, fv;
        for (int c = 0; c < 3; ++c) {
          fa.col(c) =
              Eigen::Vector3d(central_difference(x[j][c], 1e-6, [&] { return grad_area(kk); }));
          fv.col(c) =
              Eigen::Vector3d(central_difference(x[j][c], 1e-6, [&] { return grad_volume(kk); }));
        }
        EXPECT_LT(rel_err(HA[kk][j], fa), 1e-5) << "area block " << kk << j;
        if (kk != j) {
          EXPECT_LT(rel_err(HV[kk][j], fv), 1e-5) << "volume block " << kk << j;
        } else {
          EXPECT_LT(fv.cwiseAbs().maxCoeff(), 1e-9);
        }
        // Symmetry of the full Hessian.
        EXPECT_LT(rel_err(HA[kk][j], HA[j][kk].transpose()), 1e-12);
      }
  }
}

TEST(Hessian, HingeAngleMatchesFiniteDifferencesOfTheGradient) {
  std::mt19937_64 rng(8);
  for (int trial = 0; trial < 30; ++trial) {
    Hinge4 h = folded(0.5 * (trial % 3) - 0.4, 0.3 - 0.05 * (trial % 5));
    h.a += random_vec(rng, 0.1);
    h.b += random_vec(rng, 0.1);
    h.c += random_vec(rng, 0.1);
    h.d += random_vec(rng, 0.1);
    Vec3* pts[4] = {&h.a, &h.b, &h.c, &h.d};
    auto gradient = [&] {
      const auto g = k::hinge_gradient(angle_of(h), k::area_normal(h.a, h.b, h.c),
                                       k::area_normal(h.b, h.a, h.d));
      Eigen::Matrix<double, 12, 1> v;
      const Vec3 blocks[4] = {g.a, g.b, g.c, g.d};
      for (int b = 0; b < 4; ++b)
        for (int c = 0; c < 3; ++c) v[3 * b + c] = blocks[b][c];
      return v;
    };
    const Eigen::Matrix<double, 12, 12> H = k::hinge_angle_hessian(h.a, h.b, h.c, h.d);
    Eigen::Matrix<double, 12, 12> fd;
    for (int v = 0; v < 4; ++v)
      for (int c = 0; c < 3; ++c) {
        fd.col(3 * v + c) = central_difference((*pts[v])[c], 1e-6, gradient);
      }
    EXPECT_LT((H - fd).cwiseAbs().maxCoeff() / fd.cwiseAbs().maxCoeff(), 1e-5) << "trial " << trial;
    EXPECT_LT((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-9 * H.cwiseAbs().maxCoeff());
  }
}

TEST(Plaquette, SecondDerivativeOfEq7MatchesFiniteDifferencesAndClosedForm) {
  const double C = 2.5e4;
  for (double q : {1.0, 2.0, 0.5}) {
    for (double A : {500.0, 2435.0, 9000.0}) {
      const double h = 1e-5 * A;
      const double fd =
          (k::plaquette_dE_dA(C, q, 1.0 / (A + h)) - k::plaquette_dE_dA(C, q, 1.0 / (A - h))) /
          (2 * h);
      const double d2 = k::plaquette_d2E_dA2(C, q, 1.0 / A);
      EXPECT_NEAR(d2, fd, 1e-7 * d2) << "q " << q << " A " << A;
      EXPECT_NEAR(d2, q * (q + 1) * C / std::pow(A, q + 2), 1e-13 * d2);
    }
  }
  // q = 1: 2 C / A^3.
  EXPECT_NEAR(k::plaquette_d2E_dA2(C, 1.0, 1.0 / 100.0), 2 * C / 1e6, 1e-15);
}

TEST(Constraints, SurfaceAndVolumeAreEqs3And2WithTheirDerivatives) {
  const double kBT = erythro::core::units::kBT, L0 = 75.0, kc = 600.0;
  const double Ad = 1.4e8, Vd = 1.0e11;
  const k::TotalConstraint s = k::surface_constraint(kc, kBT, L0, Ad);
  const k::TotalConstraint v = k::volume_constraint(kc, kBT, L0, Vd);
  for (double r : {0.9, 0.999, 1.0, 1.02, 1.3}) {
    const double A = r * Ad, V = r * Vd;
    // Eq. 3 and Eq. 2 as printed.
    EXPECT_NEAR(s.energy(A), kc * (A - Ad) * (A - Ad) * kBT / (2 * L0 * L0 * Ad),
                1e-12 * (1 + s.energy(A)));
    EXPECT_NEAR(v.energy(V), kc * (V - Vd) * (V - Vd) * kBT / (2 * L0 * L0 * L0 * Vd),
                1e-12 * (1 + v.energy(V)));
    for (const auto& [c, Q] : {std::pair{s, A}, std::pair{v, V}}) {
      const double h = 1e-6 * Q;
      const double fd1 = (c.energy(Q + h) - c.energy(Q - h)) / (2 * h);
      const double fd2 = (c.dF_dQ(Q + h) - c.dF_dQ(Q - h)) / (2 * h);
      EXPECT_NEAR(c.dF_dQ(Q), fd1, 1e-6 * std::abs(c.d2F_dQ2() * Q));
      EXPECT_NEAR(c.d2F_dQ2(), fd2, 1e-6 * c.d2F_dQ2());
    }
  }
  EXPECT_EQ(s.energy(Ad), 0.0);
  EXPECT_EQ(s.dF_dQ(Ad), 0.0);
  EXPECT_NEAR(s.d2F_dQ2(), kc * kBT / (L0 * L0 * Ad), 1e-15 * s.d2F_dQ2());
  EXPECT_NEAR(v.d2F_dQ2(), kc * kBT / (L0 * L0 * L0 * Vd), 1e-15 * v.d2F_dQ2());
}

TEST(Hinge, BendingSecondDerivativeMatchesFiniteDifferences) {
  const double kb = 3.0, t0 = 0.05;
  for (double theta : {-0.4, 0.0, 0.05, 0.7, 2.5}) {
    double dE, d2E;
    k::hinge_bending(kb, std::cos(t0), std::sin(t0), std::cos(theta), std::sin(theta), dE, &d2E);
    EXPECT_NEAR(d2E, kb * std::cos(theta - t0), 1e-14);
    auto slope = [&](double t) {
      double d;
      k::hinge_bending(kb, std::cos(t0), std::sin(t0), std::cos(t), std::sin(t), d);
      return d;
    };
    const double h = 1e-6;
    EXPECT_NEAR(d2E, (slope(theta + h) - slope(theta - h)) / (2 * h), 1e-8);
  }
}

TEST(Eq15, WeightIsTheProductOfTheAreas) {
  const double Aa = 2300.0, Ab = 2600.0;
  const double inv_a = 1.0 / (2 * Aa), inv_b = 1.0 / (2 * Ab);
  EXPECT_NEAR(k::eq15_weight(inv_a, inv_b), Aa * Ab, 1e-12 * Aa * Ab);
  EXPECT_NEAR(k::eq15_weight_dA(inv_b), Ab, 1e-12 * Ab);  // d(A_alpha A_beta)/dA_alpha
  EXPECT_NEAR(k::eq15_weight_dA(inv_a), Aa, 1e-12 * Aa);
}

// F = H B / W against finite differences in B, W and in one hinge's weight.
TEST(Eq15, NormalizationDerivativesMatchFiniteDifferences) {
  const double H = 30, B0 = 4.0e7, W0 = 1.7e8;
  auto F = [&](double B, double W) { return k::Eq15Normalization{H, W, B}.energy(); };
  const k::Eq15Normalization n{H, W0, B0};
  EXPECT_NEAR(n.energy(), H * B0 / W0, 1e-15 * n.energy());
  const double hB = 1e-5 * B0, hW = 1e-5 * W0;
  const double FB = (F(B0 + hB, W0) - F(B0 - hB, W0)) / (2 * hB);
  const double FW = (F(B0, W0 + hW) - F(B0, W0 - hW)) / (2 * hW);
  EXPECT_NEAR(n.dF_dB(), FB, 1e-8 * std::abs(FB));
  // Changing w_h by dw changes B by b_h dw and W by dw.
  const double b = 0.37;
  EXPECT_NEAR(n.dF_dweight(b), FB * b + FW, 1e-8 * (std::abs(FB * b) + std::abs(FW)));
  // The middle matrix: second derivatives in (B, W).
  const Eigen::Matrix2d C = n.second_derivatives();
  auto dF = [&](double B, double W) {
    const k::Eq15Normalization m{H, W, B};
    return Eigen::Vector2d(m.dF_dB(), m.dF_dweight(0.0));  // (F_B, F_W)
  };
  const Eigen::Vector2d dB = (dF(B0 + hB, W0) - dF(B0 - hB, W0)) / (2 * hB);
  const Eigen::Vector2d dW = (dF(B0, W0 + hW) - dF(B0, W0 - hW)) / (2 * hW);
  EXPECT_NEAR(C(0, 0), 0.0, 1e-30);
  EXPECT_NEAR(C(0, 1), dW[0], 1e-7 * std::abs(C(0, 1)));
  EXPECT_NEAR(C(1, 0), dB[1], 1e-7 * std::abs(C(1, 0)));
  EXPECT_NEAR(C(1, 1), dW[1], 1e-7 * std::abs(C(1, 1)));
  // Uniform weights: the mean is any weight, and Eq. 15 reduces to Eq. 4.
  const double w = 2.0e3, bsum = 11.0;
  EXPECT_NEAR((k::Eq15Normalization{H, H * w, w * bsum}.energy()), bsum, 1e-12 * bsum);
}

TEST(Loads, DeadLoadEnergyIsMinusTheWork) {
  const Eigen::Vector3d f(3, -1, 2), x(10, 20, -5);
  EXPECT_DOUBLE_EQ(k::dead_load(f, x), -(30.0 - 20.0 - 10.0));
  // Linear in x: the gradient -f exactly.
  const Eigen::Vector3d dx(0.5, 0.25, -1);
  EXPECT_DOUBLE_EQ(k::dead_load(f, x + dx) - k::dead_load(f, x), -f.dot(dx));
}

TEST(Loads, TweezersGripTakesTheFivePercentAtEachEnd) {
  // 100 junctions on a line, shuffled: x = 0..99 (two share x = 50.0; ties by index).
  const int n = 100;
  Eigen::Matrix3Xd x(3, n);
  std::mt19937_64 rng(9);
  std::vector<int> perm(n);
  for (int i = 0; i < n; ++i) perm[i] = i;
  std::shuffle(perm.begin(), perm.end(), rng);
  for (int i = 0; i < n; ++i) x.col(perm[i]) = Eigen::Vector3d(i, 0.1 * i, -0.2 * i);
  const k::TweezersGrip grip = k::tweezers_grip(x, 0.05);
  ASSERT_EQ(grip.plus.size(), 5u);
  ASSERT_EQ(grip.minus.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(grip.plus[i], perm[n - 1 - i]);  // largest x first
    EXPECT_EQ(grip.minus[i], perm[i]);         // smallest x first
  }
  EXPECT_DOUBLE_EQ(grip.force_per_vertex(50.0), 10.0);  // F / N+
  // Ties are broken by index.
  Eigen::Matrix3Xd flat = Eigen::Matrix3Xd::Zero(3, 20);
  const k::TweezersGrip tie = k::tweezers_grip(flat, 0.05);
  EXPECT_EQ(tie.plus, std::vector<int>{19});
  EXPECT_EQ(tie.minus, std::vector<int>{0});
  // A fraction that selects nobody, or more than half, is refused.
  EXPECT_THROW(k::tweezers_grip(flat, 0.01), erythro::Error);
  EXPECT_THROW(k::tweezers_grip(flat, 0.6), erythro::Error);
}
