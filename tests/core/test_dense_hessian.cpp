// The whole Hessian of Eq. 1 on a 50-junction network, every term on: the assembled matrix
// (sparse part and the low-rank parts of the area, volume and Eq. 15 terms) against a dense
// finite-difference Jacobian of the gradient, entry by entry; and products along structured
// fields (dilation, radial, rigid) that, unlike random directions, load the low-rank parts
// fully, against finite differences and against identities that follow from the symmetries of
// the terms (rigid invariance, homogeneity) without any derivative code.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

#include "core/energy.hpp"
#include "mesh/generators.hpp"
#include "mesh/surface.hpp"
#include "tests/core/networks.hpp"

using namespace erythro;
using core::Energy;
using core::Hessian;
using core::Parameters;
using core::Term;
using test_support::mean_link_length;
using test_support::perturbed;

namespace {

// The level-2 icosphere of radius 1 um (162 junctions) decimated at random to 50: 96
// plaquettes, 144 links and hinges, links of ~550 nm and of unequal length.
mesh::Surface network() {
  return mesh::decimate(mesh::icosphere(2, 1000.0), 112, 7);
}

Eigen::VectorXd gradient(const Energy& e, const mesh::Points& x) {
  mesh::Points g;
  EXPECT_TRUE(e.evaluate(x, &g).feasible);
  return Eigen::Map<const Eigen::VectorXd>(g.data(), g.size());
}

mesh::Points shifted(const mesh::Points& x, const Eigen::VectorXd& v, double h) {
  mesh::Points y = x;
  Eigen::Map<Eigen::VectorXd>(y.data(), y.size()) += h * v;
  return y;
}

// Central differences of the gradient along v (h in nm along the unit direction).
Eigen::VectorXd fd_product(const Energy& e, const mesh::Points& x, const Eigen::VectorXd& v,
                           double h) {
  const Eigen::VectorXd u = v / v.norm();
  return v.norm() * (gradient(e, shifted(x, u, h)) - gradient(e, shifted(x, u, -h))) / (2 * h);
}

Eigen::VectorXd flat(const mesh::Points& x) {
  return Eigen::Map<const Eigen::VectorXd>(x.data(), x.size());
}

double rel(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).norm() / b.norm();
}

struct Scene {
  const char* name;
  Parameters p;
};

// Every term on, the area and volume of x away from their targets (so both the local parts
// c_A grad^2 A, c_V grad^2 V and the rank-one parts are non-zero), hinges folded both ways.
std::vector<Scene> scenes(const mesh::Topology& t, const mesh::Points& x, double L0) {
  Parameters a;
  a.L0_nm = L0;
  a.p_nm = 0.1 * L0;
  a.theta0_deg = 3;
  a.area_desired_nm2 = 0.93 * mesh::total_area(t, x);
  a.volume_desired_nm3 = 1.08 * mesh::enclosed_volume(t, x);
  Parameters b = a;
  b.bending = core::BendingModel::eq15;  // and its rank-two part
  b.reference = core::Reference::per_link;
  b.q = 2;
  b.theta0_deg = 8;
  return {{"eq4, global, q = 1", a}, {"eq15, per-link, q = 2", b}};
}

}  // namespace

TEST(DenseHessian, EveryEntryMatchesFiniteDifferencesOfTheGradient) {
  const mesh::Surface s = network();
  ASSERT_EQ(s.topology.num_vertices(), 50);
  const double L0 = mean_link_length(s);
  const mesh::Points x = perturbed(s.x, 0.08 * L0, 21);
  for (const Scene& sc : scenes(s.topology, x, L0)) {
    const Energy e(s.topology, sc.p, s.x, core::tweezers_loads(s.x, 20.0));
    Hessian H;
    ASSERT_TRUE(e.hessian(x, H));
    ASSERT_GT(H.U.cols(), 0) << "the low-rank part is on";
    const Eigen::MatrixXd D = H.dense();
    // Column j: (g(x + h e_j) - g(x - h e_j)) / 2h. h = 0.01 nm (2e-5 of a link): truncation
    // ~h^2 g''' and rounding ~1e-16 |g| / h are both far below 1e-7 of the largest entry.
    const int n = static_cast<int>(D.rows());
    Eigen::MatrixXd F(n, n);
    const double h = 0.01;
    for (int j = 0; j < n; ++j) {
      Eigen::VectorXd ej = Eigen::VectorXd::Zero(n);
      ej[j] = 1;
      F.col(j) = (gradient(e, shifted(x, ej, h)) - gradient(e, shifted(x, ej, -h))) / (2 * h);
    }
    const double scale = D.cwiseAbs().maxCoeff();
    const double err = (D - F).cwiseAbs().maxCoeff() / scale;
    // The Jacobian of a gradient is symmetric: a non-conservative error in the gradient would
    // show here even where the Hessian code agreed with it.
    const double asym = (F - F.transpose()).cwiseAbs().maxCoeff() / scale;
    // The low-rank part matters: its largest entry is 4e-3 (Eq. 4) and 2e-2 (Eq. 15, with its
    // rank-two part) of the matrix's largest, a thousand times the tolerance, so an error in it
    // fails the check.
    const Eigen::MatrixXd low_rank = H.U * H.C * H.U.transpose();
    const double low_rank_size = low_rank.cwiseAbs().maxCoeff() / scale;
    std::printf("[ %s ] max entry error %.2e, FD asymmetry %.2e, low-rank part %.2e of max\n",
                sc.name, err, asym, low_rank_size);
    EXPECT_LT(err, 1e-6) << sc.name;
    EXPECT_LT(asym, 1e-6) << sc.name;
    EXPECT_GT(low_rank_size, 1e3 * 1e-6) << sc.name;
  }
}

// Structured directions: the dilation x - c, the radial unit field, a rotation about the
// centroid and a translation. Along the dilation the area and volume change at first order
// (grad A . x = 2A, grad V . x = 3V), so the rank-one parts contribute c_A 2A grad A and
// c_V 3V grad V, their largest possible share.
TEST(DenseHessian, ProductsAlongStructuredFieldsMatchFiniteDifferences) {
  const mesh::Surface s = network();
  const double L0 = mean_link_length(s);
  const mesh::Points x = perturbed(s.x, 0.08 * L0, 22);
  const Eigen::Vector3d c = x.rowwise().mean();
  const mesh::Points about = x.colwise() - c;
  mesh::Points radial = about;
  for (int v = 0; v < x.cols(); ++v) radial.col(v).normalize();
  mesh::Points rotation(3, x.cols()), translation(3, x.cols());
  const Eigen::Vector3d w = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  for (int v = 0; v < x.cols(); ++v) {
    rotation.col(v) = w.cross(about.col(v));
    translation.col(v) = Eigen::Vector3d(0.2, 0.7, -0.4);
  }
  const struct {
    const char* name;
    Eigen::VectorXd v;
  } fields[] = {{"dilation", flat(about)},
                {"radial", flat(radial)},
                {"rotation", flat(rotation)},
                {"translation", flat(translation)}};
  for (const Scene& sc : scenes(s.topology, x, L0)) {
    const Energy e(s.topology, sc.p, s.x);
    Hessian H;
    ASSERT_TRUE(e.hessian(x, H));
    const Eigen::MatrixXd D = H.dense();
    // A typical size of H v: |H| |v|.
    const double norm_H = D.cwiseAbs().maxCoeff() * std::sqrt(double(D.rows()));
    for (const auto& f : fields) {
      const Eigen::VectorXd Hv = H.apply(f.v);
      EXPECT_LT((Hv - D * f.v).norm(), 1e-12 * norm_H * f.v.norm()) << sc.name << " " << f.name;
      const Eigen::VectorXd fd = fd_product(e, x, f.v, 0.01);
      const double err = (Hv - fd).norm() / (norm_H * f.v.norm());
      std::printf("[ %s, %s ] |Hv - fd| / (|H||v|) = %.2e, |Hv| / (|H||v|) = %.2e\n", sc.name,
                  f.name, err, Hv.norm() / (norm_H * f.v.norm()));
      EXPECT_LT(err, 1e-8) << sc.name << " " << f.name;
    }
  }
}

// Identities of the symmetries, each for the terms it holds for (no derivative code involved):
// - E(R x + t) = E(x) for the internal terms, so H t = 0 and, differentiating grad E(R x) =
//   R grad E(x) at R = I, H (w x x) = w x g, vertex by vertex, away from equilibrium too;
// - a term homogeneous of degree d, E(s x) = s^d E(x), has grad E(s x) = s^(d-1) grad E(x),
//   so H x = (d - 1) g: the plaquettes C/A^q, d = -2q; bending (Eq. 4, and Eq. 15, whose
//   weights enter over their mean), d = 0;
// - the constraints: with c = k kBT/(L0^2 A_t), g = c (A - A_t) grad A, and grad A being of
//   degree 1, H x = c (grad A (grad A . x) + (A - A_t) grad A) = g (3A - A_t)/(A - A_t); the
//   volume likewise, g (5V - 2V_t)/(V - V_t). These are mostly the rank-one parts.
TEST(DenseHessian, SymmetryIdentitiesHold) {
  const mesh::Surface s = network();
  const double L0 = mean_link_length(s);
  const mesh::Points x = perturbed(s.x, 0.08 * L0, 23);
  const Eigen::VectorXd X = flat(x);
  for (const Scene& sc : scenes(s.topology, x, L0)) {
    const auto only = [&](double Parameters::*scale) {
      Parameters p = sc.p;
      p.scale_wlc = p.scale_plaquette = p.scale_bending = p.scale_surface = p.scale_volume = 0;
      p.*scale = 1;
      return p;
    };
    // Rigid motions, all terms together.
    {
      const Energy e(s.topology, sc.p, s.x);
      Hessian H;
      ASSERT_TRUE(e.hessian(x, H));
      const Eigen::VectorXd g = gradient(e, x);
      const Eigen::Vector3d w(0.6, 0.1, -0.4);
      Eigen::VectorXd rot(X.size()), wg(X.size()), t(X.size());
      for (int v = 0; v < x.cols(); ++v) {
        rot.segment<3>(3 * v) = w.cross(x.col(v));
        wg.segment<3>(3 * v) = w.cross(Eigen::Vector3d(g.segment<3>(3 * v)));
        t.segment<3>(3 * v) = Eigen::Vector3d(1, -2, 0.5);
      }
      EXPECT_LT(rel(H.apply(rot), wg), 1e-9) << sc.name;
      EXPECT_LT(H.apply(t).norm(), 1e-10 * H.apply(rot).norm() * t.norm() / rot.norm()) << sc.name;
    }
    const struct {
      const char* name;
      double Parameters::*term;
    } homogeneous[] = {{"plaquette", &Parameters::scale_plaquette},
                       {"bending", &Parameters::scale_bending}};
    for (const auto& term : homogeneous) {
      const Parameters p = only(term.term);
      const double d = term.term == &Parameters::scale_plaquette ? -2 * p.q : 0.0;
      const Energy e(s.topology, p, s.x);
      Hessian H;
      ASSERT_TRUE(e.hessian(x, H));
      EXPECT_LT(rel(H.apply(X), (d - 1) * gradient(e, x)), 1e-9) << sc.name << " " << term.name;
    }
    {
      const Energy e(s.topology, only(&Parameters::scale_surface), s.x);
      Hessian H;
      ASSERT_TRUE(e.hessian(x, H));
      const double A = mesh::total_area(s.topology, x), At = e.area_desired();
      EXPECT_LT(rel(H.apply(X), (3 * A - At) / (A - At) * gradient(e, x)), 1e-9) << sc.name;
    }
    {
      const Energy e(s.topology, only(&Parameters::scale_volume), s.x);
      Hessian H;
      ASSERT_TRUE(e.hessian(x, H));
      const double V = mesh::enclosed_volume(s.topology, x), Vt = e.volume_desired();
      EXPECT_LT(rel(H.apply(X), (5 * V - 2 * Vt) / (V - Vt) * gradient(e, x)), 1e-9) << sc.name;
    }
  }
}
