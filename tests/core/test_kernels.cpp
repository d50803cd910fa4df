// Element kernels against finite differences and against the paper's formulas.
#include <gtest/gtest.h>

#include <random>
#include <type_traits>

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
