// The assembled Hessian of Eq. 1 (core/hessian.hpp): products H v against central differences
// of the analytic gradient for every term and both bending models, symmetry, the convex
// approximation's positive semi-definiteness, and the rigid-body null space.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "core/energy.hpp"
#include "mesh/generators.hpp"
#include "tests/core/networks.hpp"

using namespace erythro;
using core::Energy;
using core::Hessian;
using core::HessianKind;
using core::Parameters;
using test_support::mean_link_length;
using test_support::perturbed;

namespace {

mesh::Surface network() {
  return mesh::decimate(mesh::icosphere(3, 1000.0), 400, 11);
}

Eigen::VectorXd gradient(const Energy& e, const mesh::Points& x) {
  mesh::Points g;
  EXPECT_TRUE(e.evaluate(x, &g).feasible);
  return Eigen::Map<const Eigen::VectorXd>(g.data(), g.size());
}

// Relative error of H v against (g(x + h v) - g(x - h v)) / 2h for random directions v.
double product_error(const Energy& e, const mesh::Points& x,
                     HessianKind kind = HessianKind::exact) {
  Hessian H;
  EXPECT_TRUE(e.hessian(x, H, kind));
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01;
  double worst = 0;
  for (int trial = 0; trial < 3; ++trial) {
    Eigen::VectorXd v(x.size());
    for (auto& c : v) c = n01(rng);
    v /= v.norm();
    const double h = 1e-3;
    mesh::Points xp = x, xm = x;
    Eigen::Map<Eigen::VectorXd>(xp.data(), xp.size()) += h * v;
    Eigen::Map<Eigen::VectorXd>(xm.data(), xm.size()) -= h * v;
    const Eigen::VectorXd fd = (gradient(e, xp) - gradient(e, xm)) / (2 * h);
    worst = std::max(worst, (H.apply(v) - fd).norm() / fd.norm());
  }
  return worst;
}

struct Scene {
  const char* name;
  Parameters p;
  bool loads = false;
};

std::vector<Scene> scenes(double L0) {
  Parameters base;
  base.L0_nm = L0;
  base.p_nm = 0.1 * L0;
  auto only = [&](double Parameters::*scale) {
    Parameters p = base;
    p.scale_wlc = p.scale_plaquette = p.scale_bending = p.scale_surface = p.scale_volume = 0;
    p.*scale = 1;
    return p;
  };
  std::vector<Scene> s;
  s.push_back({"wlc", only(&Parameters::scale_wlc)});
  s.push_back({"plaquette", only(&Parameters::scale_plaquette)});
  s.push_back({"bending eq4", only(&Parameters::scale_bending)});
  Parameters b15 = only(&Parameters::scale_bending);
  b15.bending = core::BendingModel::eq15;
  s.push_back({"bending eq15", b15});
  s.push_back({"surface", only(&Parameters::scale_surface)});
  s.push_back({"volume", only(&Parameters::scale_volume)});
  Parameters all15 = base;
  all15.bending = core::BendingModel::eq15;
  all15.theta0_deg = 5;
  s.push_back({"all eq15", all15});
  Parameters q2 = base;
  q2.q = 2;
  q2.reference = core::Reference::per_link;
  s.push_back({"all, q = 2, per-link", q2});
  s.push_back({"all with loads", base, true});
  // Area and volume off their targets, so that the constraints' sparse parts are non-zero.
  Parameters off = base;
  off.area_desired_nm2 = 1.1e7;
  off.volume_desired_nm3 = 3.5e9;
  s.push_back({"all, constraints stretched", off});
  return s;
}

}  // namespace

TEST(Hessian, ProductsMatchFiniteDifferencesOfTheGradient) {
  const mesh::Surface s = network();
  const double L0 = mean_link_length(s);
  const mesh::Points x = perturbed(s.x, 0.08 * L0, 3);
  for (const Scene& sc : scenes(L0)) {
    std::vector<core::PointLoad> loads;
    if (sc.loads) loads = core::tweezers_loads(s.x, 100.0);
    const Energy e(s.topology, sc.p, s.x, loads);
    const double err = product_error(e, x);
    std::printf("%s %.2e\n", sc.name, err);
    EXPECT_LT(err, 1e-5) << sc.name;
  }
}

TEST(Hessian, IsSymmetricAndTheConvexKindIsPositiveSemidefinite) {
  const mesh::Surface s = mesh::decimate(mesh::icosphere(2, 500.0), 100, 2);
  const double L0 = mean_link_length(s);
  const mesh::Points x = perturbed(s.x, 0.1 * L0, 9);
  for (const Scene& sc : scenes(L0)) {
    const Energy e(s.topology, sc.p, s.x);
    Hessian H;
    ASSERT_TRUE(e.hessian(x, H, HessianKind::exact));
    const Eigen::MatrixXd D = H.dense();
    // The stored upper triangle reproduces the products of the full symmetric matrix.
    Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(D.rows(), -1, 1);
    EXPECT_LT((D * v - H.apply(v)).norm(), 1e-12 * (D * v).norm() + 1e-300) << sc.name;
    ASSERT_TRUE(e.hessian(x, H, HessianKind::convex));
    const Eigen::VectorXd ev =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(H.dense()).eigenvalues();
    EXPECT_GE(ev.minCoeff(), -1e-10 * ev.cwiseAbs().maxCoeff()) << sc.name;
  }
}

TEST(Hessian, TranslationsAreNullModes) {
  const mesh::Surface s = network();
  const double L0 = mean_link_length(s);
  const mesh::Points x = perturbed(s.x, 0.05 * L0, 4);
  Parameters p;
  p.L0_nm = L0;
  p.p_nm = 0.1 * L0;
  p.bending = core::BendingModel::eq15;
  const Energy e(s.topology, p, s.x);
  Hessian H;
  ASSERT_TRUE(e.hessian(x, H));
  for (int c = 0; c < 3; ++c) {
    Eigen::VectorXd t = Eigen::VectorXd::Zero(x.size());
    for (int v = 0; v < x.cols(); ++v) t[3 * v + c] = 1;
    const Eigen::VectorXd Ht = H.apply(t);
    // Relative to the size of a typical column of H.
    Eigen::VectorXd unit = Eigen::VectorXd::Zero(x.size());
    unit[c] = 1;
    EXPECT_LT(Ht.norm(), 1e-9 * H.apply(unit).norm() * std::sqrt(double(x.cols())));
  }
}

TEST(Hessian, OutsideTheDomainIsReported) {
  const mesh::Surface s = network();
  Parameters p;
  p.L0_nm = mean_link_length(s);
  const Energy e(s.topology, p, s.x);
  mesh::Points x = s.x;
  x.col(0) *= 3;  // links of vertex 0 beyond Lmax
  Hessian H;
  EXPECT_FALSE(e.hessian(x, H));
}
