// The pluggable spectrin link laws (core/link_laws.hpp, core/link_table.hpp): each law's tension
// and stiffness against finite differences of its energy, the whole Energy's gradient and Hessian
// with each law, the stress-free reference with each law, the moduli measured from the energy
// against the closed forms, a table sampled from the WLC converging to the WLC at the
// interpolant's order, the CSV parser's errors, and the validation of the laws' parameters.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>
#include <type_traits>
#include <variant>

#include "base/error.hpp"
#include "core/energy.hpp"
#include "core/link_laws.hpp"
#include "core/link_table.hpp"
#include "core/moduli.hpp"
#include "core/units.hpp"
#include "mesh/generators.hpp"
#include "tests/core/networks.hpp"
#include "tests/temp_path.hpp"

using namespace erythro;
using core::Energy;
using core::LinkLaw;
using core::LinkTable;
using core::Parameters;
using core::Term;
using core::units::kBT;
using test_support::mean_link_length;
using test_support::perturbed;
using ::testing::HasSubstr;

namespace {

// A table of f(L) on the knots e_k = frac Lmax (k/n)^power, k = 0..n (power 1: uniform).
std::shared_ptr<const LinkTable> sampled_table(const core::kernels::AnyLinkLaw& law, int n,
                                               double frac, double power = 1.0) {
  std::vector<double> e(n + 1), f(n + 1);
  for (int k = 0; k <= n; ++k) {
    e[k] = frac * law.max_length() * std::pow(double(k) / n, power);
    f[k] = law.tension(e[k]);
  }
  return std::make_shared<const LinkTable>(e, f, "sampled");
}

std::shared_ptr<const LinkTable> wlc_table(const Parameters& p, int n, double frac = 0.9,
                                           double power = 1.0) {
  return sampled_table(core::kernels::Wlc{kBT / p.p_nm, p.lmax_nm()}, n, frac, power);
}

// A measured-looking curve for a 75 nm link with a softening stretch (force falling from 90 to
// 110 nm, as where a domain unfolds), on uneven knots.
std::shared_ptr<const LinkTable> softening_table() {
  return std::make_shared<const LinkTable>(
      std::vector<double>{0, 20, 50, 75, 90, 110, 150, 200, 220},
      std::vector<double>{0, 0.08, 0.22, 0.36, 0.5, 0.35, 0.45, 1.5, 4.0}, "softening");
}

struct Law {
  std::string name;
  Parameters p;
};

// Every law, at the link length and persistence length of `base`.
std::vector<Law> laws(const Parameters& base) {
  std::vector<Law> v;
  auto add = [&](std::string name, auto&& set) {
    Parameters p = base;
    set(p);
    v.push_back({std::move(name), p});
  };
  add("wlc", [](Parameters&) {});
  add("fene matched", [](Parameters& p) { p.link_law = LinkLaw::fene; });
  add("fene k=0.01", [](Parameters& p) {
    p.link_law = LinkLaw::fene;
    p.fene_k_pN_per_nm = 0.01 * 75.0 / p.L0_nm;
  });
  add("hardening default", [](Parameters& p) { p.link_law = LinkLaw::wlc_hardening; });
  add("hardening onset 0.7 n 4", [](Parameters& p) {
    p.link_law = LinkLaw::wlc_hardening;
    p.hardening_onset_ratio = 0.7;
    p.hardening_exponent = 4;
    p.hardening_beta = 50;
  });
  add("tabulated wlc uniform", [](Parameters& p) {
    p.link_law = LinkLaw::tabulated;
    p.link_table = wlc_table(p, 200);
  });
  add("tabulated wlc uneven", [](Parameters& p) {
    p.link_law = LinkLaw::tabulated;
    p.link_table = wlc_table(p, 150, 0.9, 1.3);
  });
  add("tabulated softening", [](Parameters& p) {
    p.link_law = LinkLaw::tabulated;
    p.link_table = softening_table();
    p.link_table_scale = p.L0_nm / 75.0;  // the table is for L0 = 75 nm
  });
  return v;
}

Parameters only(Parameters p, Term t) {
  p.scale_wlc = t == Term::wlc;
  p.scale_plaquette = t == Term::plaquette;
  p.scale_bending = t == Term::bending;
  p.scale_surface = t == Term::surface;
  p.scale_volume = t == Term::volume;
  return p;
}

double min_link_length(const mesh::Surface& s) {
  double m = 1e300;
  for (const auto& l : s.topology.links()) m = std::min(m, (s.x.col(l[0]) - s.x.col(l[1])).norm());
  return m;
}

// Max-norm relative error of the analytic gradient against central differences on `count`
// random coordinates, step h (the pattern of test_energy.cpp).
double gradient_error(const Energy& energy, const mesh::Points& x, double h, int count,
                      uint64_t seed) {
  mesh::Points g;
  EXPECT_TRUE(energy.evaluate(x, &g).feasible);
  std::vector<int> idx(x.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::shuffle(idx.begin(), idx.end(), std::mt19937_64(seed));
  if (count < static_cast<int>(idx.size())) idx.resize(count);
  mesh::Points y = x;
  double err = 0;
  for (int i : idx) {
    const double keep = y.data()[i];
    y.data()[i] = keep + h;
    const double ep = energy.evaluate(y).total();
    y.data()[i] = keep - h;
    const double em = energy.evaluate(y).total();
    y.data()[i] = keep;
    err = std::max(err, std::abs((ep - em) / (2 * h) - g.data()[i]));
  }
  return err / g.cwiseAbs().maxCoeff();
}

Eigen::VectorXd gradient(const Energy& e, const mesh::Points& x) {
  mesh::Points g;
  EXPECT_TRUE(e.evaluate(x, &g).feasible);
  return Eigen::Map<const Eigen::VectorXd>(g.data(), g.size());
}

// Relative error of H v against (g(x + h v) - g(x - h v)) / 2h (the pattern of test_hessian.cpp).
double hessian_product_error(const Energy& e, const mesh::Points& x) {
  core::Hessian H;
  EXPECT_TRUE(e.hessian(x, H));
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

void expect_agree(const core::ModulusPair& m, double tol, const std::string& what) {
  EXPECT_NEAR(m.measured / m.closed_form, 1.0, tol)
      << what << ": measured " << m.measured << ", closed form " << m.closed_form;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

// ---- The kernels ----

TEST(LinkLaws, TensionAndStiffnessAreDerivativesOfTheEnergy) {
  const Parameters base;  // L0 = 75 nm, p = 7.5 nm, Lmax = 3.17 L0
  for (const Law& law : laws(base)) {
    const auto w = core::make_link_law(law.p);
    EXPECT_EQ(w.kind(), law.p.link_law);
    double err_t = 0, err_s = 0;
    for (double frac = 0.013; frac < 0.95; frac += 0.0171) {
      const double L = frac * w.max_length(), h = 1e-5 * w.max_length();
      double t, s;
      const double V = w.eval(L, t, &s);
      // The same expressions (to rounding: FMA contraction may differ between inlined copies).
      EXPECT_NEAR(V, w.energy(L), 1e-14 * std::abs(V));
      EXPECT_NEAR(t, w.tension(L), 1e-14 * std::abs(t));
      EXPECT_NEAR(s, w.stiffness(L), 1e-14 * std::abs(s));
      const double fd_t = (w.energy(L + h) - w.energy(L - h)) / (2 * h);
      const double fd_s = (w.tension(L + h) - w.tension(L - h)) / (2 * h);
      err_t = std::max(err_t, std::abs(fd_t - t) / (std::abs(t) + 1e-3));
      err_s = std::max(err_s, std::abs(fd_s - s) / (std::abs(s) + 1e-5));
    }
    std::printf("[ kernel ] %-24s FD error: tension %.1e, stiffness %.1e (relative)\n",
                law.name.c_str(), err_t, err_s);
    EXPECT_LT(err_t, 1e-7) << law.name;
    EXPECT_LT(err_s, 1e-6) << law.name;
    EXPECT_EQ(w.energy(0), 0.0) << law.name;

    // The rescalings: a V(L), and s V(L/s) with f(L/s) and f'(L/s)/s.
    const double L = 0.4 * w.max_length();
    const auto a = w.force_scaled(0.3), st = w.extension_scaled(1.7);
    EXPECT_NEAR(a.energy(L), 0.3 * w.energy(L), 1e-13 * w.energy(L)) << law.name;
    EXPECT_NEAR(a.stiffness(L), 0.3 * w.stiffness(L), 1e-13 * std::abs(w.stiffness(L)));
    EXPECT_NEAR(st.max_length(), 1.7 * w.max_length(), 1e-12 * w.max_length()) << law.name;
    EXPECT_NEAR(st.energy(1.7 * L), 1.7 * w.energy(L), 1e-12 * w.energy(L)) << law.name;
    EXPECT_NEAR(st.tension(1.7 * L), w.tension(L), 1e-12 * std::abs(w.tension(L))) << law.name;
    EXPECT_NEAR(st.stiffness(1.7 * L), w.stiffness(L) / 1.7, 1e-12 * std::abs(w.stiffness(L)))
        << law.name;
  }
}

namespace {
// The law of `w`'s kind with coefficient k (in coefficients() order) moved by dc.
core::kernels::AnyLinkLaw with_coefficient(const core::kernels::AnyLinkLaw& w, int k, double dc) {
  using namespace core::kernels;
  Coefficients c = w.coefficients();
  c[k] += dc;
  return std::visit(
      [&](const auto& law) -> AnyLinkLaw {
        using L = std::decay_t<decltype(law)>;
        if constexpr (std::is_same_v<L, Wlc>) return Wlc{c[0], c[1]};
        if constexpr (std::is_same_v<L, Fene>) return Fene{c[0], c[1]};
        if constexpr (std::is_same_v<L, WlcHardening>)
          return WlcHardening{Wlc{c[0], c[1]}, c[2], c[3], law.n};
        if constexpr (std::is_same_v<L, Tabulated>)
          return Tabulated{law.table, c[1], 1 / c[1], c[0]};
      },
      w.variant());
}
}  // namespace

// tension_gradient() and energy_gradient() against central differences of the tension and the
// energy in each coefficient, and the hardening exponent's d/dn against the law's own integers:
// its added tension at n + 1 is y times that at n.
TEST(LinkLaws, TensionGradientMatchesDifferencesInTheCoefficients) {
  for (const Law& law : laws(Parameters{})) {
    const auto w = core::make_link_law(law.p);
    const auto c = w.coefficients();
    double err = 0, err_e = 0;
    for (double frac = 0.05; frac < 0.95; frac += 0.083) {
      const double L = frac * w.max_length();
      const auto d = w.tension_gradient(L), dE = w.energy_gradient(L);
      for (int k = 0; k < 4; ++k) {
        if (c[k] == 0) continue;
        const double h = 1e-6 * std::abs(c[k]);
        const auto plus = with_coefficient(w, k, h), minus = with_coefficient(w, k, -h);
        const double fd = (plus.tension(L) - minus.tension(L)) / (2 * h);
        err = std::max(err, std::abs(fd - d[k]) / (std::abs(d[k]) + 1e-9 / c[k]));
        const double fd_e = (plus.energy(L) - minus.energy(L)) / (2 * h);
        err_e = std::max(err_e, std::abs(fd_e - dE[k]) / (std::abs(dE[k]) + 1e-9 / c[k]));
      }
      if (law.p.link_law == LinkLaw::wlc_hardening) {
        const auto& hw = std::get<core::kernels::WlcHardening>(w.variant());
        auto added = [&](int n, bool energy) {
          core::kernels::WlcHardening m = hw;
          m.n = n;
          const core::kernels::AnyLinkLaw any(m);
          return energy ? any.energy(L) - hw.wlc.energy(L) : any.tension(L) - hw.wlc.tension(L);
        };
        const int n = hw.n;
        const double a = added(n, false), b = added(n + 1, false);
        const double expected = a > 0 ? a * std::log(b / a) : 0.0;
        // Below the onset the differences are rounding of the law's own value: the floors.
        EXPECT_NEAR(d[4], expected, 1e-10 * std::abs(expected) + 1e-14 * std::abs(w.tension(L)))
            << law.name;
        // The added energy A Lmax y^n / n: y = (n + 1) E(n + 1) / (n E(n)).
        const double ae = added(n, true), be = added(n + 1, true);
        const double expected_e = ae > 0 ? ae * (std::log((n + 1) * be / (n * ae)) - 1.0 / n) : 0.0;
        EXPECT_NEAR(dE[4], expected_e, 1e-8 * std::abs(expected_e) + 1e-14 * std::abs(w.energy(L)))
            << law.name;
      } else {
        EXPECT_EQ(d[4], 0.0) << law.name;
        EXPECT_EQ(dE[4], 0.0) << law.name;
      }
    }
    std::printf("[ kernel ] %-24s FD error: dV'/dc %.1e, dV/dc %.1e (relative)\n", law.name.c_str(),
                err, err_e);
    EXPECT_LT(err, 1e-6) << law.name;
    EXPECT_LT(err_e, 1e-6) << law.name;
  }
}

TEST(LinkLaws, FeneFormulaAndMatchedSpringConstant) {
  Parameters p;
  p.link_law = LinkLaw::fene;
  p.fene_k_pN_per_nm = 0.02;
  const auto w = core::make_link_law(p);
  const double lmax = p.lmax_nm(), L = 100, x = L / lmax;
  EXPECT_NEAR(w.energy(L), -0.5 * 0.02 * lmax * lmax * std::log(1 - x * x), 1e-12);
  EXPECT_NEAR(w.tension(L), 0.02 * L / (1 - x * x), 1e-14);
  EXPECT_NEAR(w.energy(1e-3) / (0.5 * 0.02 * 1e-6), 1.0, 1e-6);  // Hookean at small L
  EXPECT_EQ(w.max_length(), lmax);

  // Unset k: the WLC network's shear modulus (and with q = 1 its K, E and nu). The shear modulus
  // of a law is (sqrt(3)/4) (3 V'(L0)/L0 + V''(L0)) (docs/model.md), so the matched k solves
  // 3 V'_F/L0 + V''_F = 3 V'_W/L0 + V''_W with, at x0 = L0/Lmax,
  //   FENE: V' = k L0 / (1 - x0^2),  V'' = k (1 + x0^2) / (1 - x0^2)^2;
  //   WLC (Eqs. 8-9): V' = kBT/p [1/(4 (1 - x0)^2) - 1/4 + x0],  V'' = kBT/(p Lmax) [1/(2 (1 -
  //   x0)^3) + 1].
  p.fene_k_pN_per_nm.reset();
  const double k = core::fene_matched_k(p);
  const double x0 = p.L0_nm / lmax;
  const double wlc_t = kBT / p.p_nm * (0.25 / ((1 - x0) * (1 - x0)) - 0.25 + x0);
  const double wlc_s = kBT / (p.p_nm * lmax) * (0.5 / std::pow(1 - x0, 3) + 1);
  const double k_closed = (3 * wlc_t / p.L0_nm + wlc_s) /
                          (3 / (1 - x0 * x0) + (1 + x0 * x0) / ((1 - x0 * x0) * (1 - x0 * x0)));
  std::printf(
      "[ fene ] matched k = %.6g pN/nm (closed form %.6g); tension at L0: FENE %.5g pN, "
      "WLC %.5g pN\n",
      k, k_closed, core::make_link_law(p).tension(p.L0_nm),
      core::kernels::Wlc{kBT / p.p_nm, lmax}.tension(p.L0_nm));
  EXPECT_NEAR(k / k_closed, 1.0, 1e-12);
  // core/parameters.hpp and docs/model.md quote it to four digits: 0.004091 pN/nm.
  EXPECT_NEAR(k_closed, 0.004091, 5e-7);
  const auto mf = core::homogenized_moduli(p), mw = core::homogenized_moduli(Parameters{});
  EXPECT_NEAR(mf.mu_uN_per_m.closed_form / mw.mu_uN_per_m.closed_form, 1.0, 1e-12);
  EXPECT_NEAR(mf.K_uN_per_m.closed_form / mw.K_uN_per_m.closed_form, 1.0, 1e-12);
  EXPECT_NEAR(mf.E_uN_per_m.closed_form / mw.E_uN_per_m.closed_form, 1.0, 1e-12);
  EXPECT_NEAR(mf.mu_uN_per_m.measured / mw.mu_uN_per_m.measured, 1.0, 1e-6);
  EXPECT_NEAR(mf.mu_uN_per_m.measured, 8.3, 0.17);  // the paper's mu_0 carries over
}

TEST(LinkLaws, HardeningIsTheWlcBelowOnsetC2AtOnsetAndStifferAbove) {
  Parameters p;
  p.link_law = LinkLaw::wlc_hardening;
  p.hardening_onset_ratio = 1.2;
  p.hardening_exponent = 3;
  const auto w = core::make_link_law(p);
  const core::kernels::Wlc wlc{kBT / p.p_nm, p.lmax_nm()};
  for (double L : {10.0, 50.0, 75.0, 89.9})
    EXPECT_EQ(w.energy(L), wlc.energy(L)) << L;  // 89.9 < L_h = 90
  // V, V' and V'' are continuous at L_h (n = 3: V'' has a kink, V''' jumps).
  const double Lh = 1.2 * p.L0_nm, d = 1e-7;
  EXPECT_NEAR(w.energy(Lh + d), w.energy(Lh - d), 1e-6 * w.tension(Lh));
  EXPECT_NEAR(w.tension(Lh + d), w.tension(Lh - d), 1e-6 * w.stiffness(Lh));
  EXPECT_NEAR(w.stiffness(Lh + d), w.stiffness(Lh - d), 1e-6 * w.stiffness(Lh));
  // Formula above L_h.
  const double L = 150, y = (L - Lh) / p.lmax_nm(), a = kBT / p.p_nm * p.hardening_beta;
  EXPECT_NEAR(w.tension(L), wlc.tension(L) + a * y * y, 1e-12);
  EXPECT_NEAR(w.energy(L), wlc.energy(L) + a * p.lmax_nm() * y * y * y / 3, 1e-9);

  // Default (L_h = L0, beta = 87, n = 4): the moduli of the WLC, and at 50% link strain the
  // WLC's stiffness at 100% strain (the calibration quoted in core/parameters.hpp).
  const Parameters d0 = [] {
    Parameters q;
    q.link_law = LinkLaw::wlc_hardening;
    return q;
  }();
  const auto h = core::make_link_law(d0);
  EXPECT_NEAR(h.tension(d0.L0_nm), wlc.tension(d0.L0_nm), 1e-15);
  EXPECT_NEAR(h.stiffness(d0.L0_nm), wlc.stiffness(d0.L0_nm), 1e-17);
  EXPECT_NEAR(core::homogenized_moduli(d0).mu_uN_per_m.measured /
                  core::homogenized_moduli(Parameters{}).mu_uN_per_m.measured,
              1.0, 1e-9);
  const double ratio = h.stiffness(1.5 * d0.L0_nm) / wlc.stiffness(2.0 * d0.L0_nm);
  std::printf("[ hardening ] stiffness at 50%% strain / WLC's at 100%%: %.3f\n", ratio);
  EXPECT_NEAR(ratio, 1.0, 0.01);
  EXPECT_GT(h.tension(1.5 * d0.L0_nm), 1.2 * wlc.tension(1.5 * d0.L0_nm));
  EXPECT_LT(h.tension(1.01 * d0.L0_nm), (1 + 1e-5) * wlc.tension(1.01 * d0.L0_nm));
}

TEST(LinkLaws, TabulatedInterpolantPassesThroughTheKnotsAndKeepsTheirMonotonicity) {
  const auto t = softening_table();
  const core::kernels::AnyLinkLaw w = core::kernels::Tabulated{t, 1.0, 1.0, 1.0};
  for (int k = 0; k + 1 < t->size(); ++k)
    EXPECT_NEAR(w.tension(t->extension_nm()[k]), t->force_pN()[k], 1e-14) << k;
  EXPECT_DOUBLE_EQ(w.max_length(), 220.0);
  // Monotone data stay monotone between knots (Fritsch-Carlson): no overshoot past 0.5 pN at
  // the local maximum at 90 nm, and a falling force between 90 and 110 nm.
  double top = 0;
  for (double L = 0; L < 219.9; L += 0.05) {
    double f;
    const auto kk = [&](double e) {
      int i = 0;
      while (t->extension_nm()[i + 1] <= e) ++i;
      return i;
    };
    t->eval(L, f);
    const int i = kk(L);
    const double lo = std::min(t->force_pN()[i], t->force_pN()[i + 1]);
    const double hi = std::max(t->force_pN()[i], t->force_pN()[i + 1]);
    EXPECT_GE(f, lo - 1e-12) << L;
    EXPECT_LE(f, hi + 1e-12) << L;
    if (L < 110) top = std::max(top, f);
  }
  EXPECT_LE(top, 0.5 + 1e-12);
  EXPECT_LT(w.stiffness(100.0), 0.0);
  // The energy is the integral of the force: Simpson on a fine grid.
  double simpson = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double a = 200.0 * i / n, b = 200.0 * (i + 1) / n;
    simpson += (b - a) / 6 * (w.tension(a) + 4 * w.tension(0.5 * (a + b)) + w.tension(b));
  }
  EXPECT_NEAR(w.energy(200.0), simpson, 1e-9 * simpson);
}

// ---- The whole energy with each law ----

TEST(LinkLaws, EnergyGradientMatchesFiniteDifferencesWithEveryLaw) {
  const mesh::Surface s = mesh::decimate(mesh::icosphere(4, 3270.0), 800, 7);
  Parameters base;
  base.L0_nm = mean_link_length(s);
  base.p_nm = 0.1 * base.L0_nm;
  const mesh::Points x = perturbed(s.x, 0.1 * min_link_length(s), 11);
  const double h = 1e-4 * min_link_length(s);
  for (const Law& law : laws(base)) {
    const Energy links(s.topology, only(law.p, Term::wlc), s.x);
    const double e1 = gradient_error(links, x, h, 400, 1);
    Parameters all = law.p;
    all.q = 1.5;
    all.bending = core::BendingModel::eq15;
    all.reference = core::Reference::per_link;
    const Energy total(s.topology, all, s.x, core::tweezers_loads(s.x, 50.0));
    const double e2 = gradient_error(total, x, h, 400, 2);
    std::printf("[ gradient ] %-24s links %.2e, total per-link %.2e (max relative error)\n",
                law.name.c_str(), e1, e2);
    EXPECT_LT(e1, 1e-6) << law.name;
    EXPECT_LT(e2, 1e-6) << law.name;
  }
}

TEST(LinkLaws, HessianMatchesFiniteDifferencesOfTheGradientWithEveryLaw) {
  const mesh::Surface s = mesh::decimate(mesh::icosphere(3, 1000.0), 400, 11);
  Parameters base;
  base.L0_nm = mean_link_length(s);
  base.p_nm = 0.1 * base.L0_nm;
  const mesh::Points x = perturbed(s.x, 0.08 * base.L0_nm, 3);
  for (const Law& law : laws(base)) {
    const double e1 = hessian_product_error(Energy(s.topology, only(law.p, Term::wlc), s.x), x);
    Parameters all = law.p;
    all.q = 2;
    all.reference = core::Reference::per_link;
    const double e2 = hessian_product_error(Energy(s.topology, all, s.x), x);
    std::printf("[ hessian ] %-24s links %.2e, total per-link %.2e (relative error of H v)\n",
                law.name.c_str(), e1, e2);
    EXPECT_LT(e1, 1e-5) << law.name;
    EXPECT_LT(e2, 1e-5) << law.name;
  }
}

TEST(LinkLaws, ConvexHessianIsPositiveSemidefiniteWithEveryLaw) {
  // Stretched by 25%, so that links of the softening table sit where its force falls.
  const mesh::Surface s = mesh::decimate(mesh::icosphere(2, 500.0), 100, 2);
  Parameters base;
  base.L0_nm = mean_link_length(s);
  base.p_nm = 0.1 * base.L0_nm;
  const mesh::Points x = 1.15 * perturbed(s.x, 0.05 * base.L0_nm, 9);
  for (const Law& law : laws(base)) {
    const Energy e(s.topology, law.p, s.x);
    if (law.name == "tabulated softening") {
      int softening = 0;
      for (int i = 0; i < s.topology.num_links(); ++i) {
        const auto& l = s.topology.links()[i];
        double t, k;
        e.link_derivatives(i, (x.col(l[0]) - x.col(l[1])).norm(), t, k);
        softening += k < 0;
      }
      EXPECT_GT(softening, 10);  // links where the force falls (V'' < 0), clamped to 0
    }
    core::Hessian H;
    ASSERT_TRUE(e.hessian(x, H, core::HessianKind::convex)) << law.name;
    const Eigen::VectorXd ev =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(H.dense()).eigenvalues();
    EXPECT_GE(ev.minCoeff(), -1e-10 * ev.cwiseAbs().maxCoeff()) << law.name;
  }
}

TEST(LinkLaws, StressFreeReferenceHasNoInPlaneForceWithEveryLaw) {
  // (1) The icosahedron with edge L0: C_q balances every law's tension at L0.
  {
    const Parameters base;
    const mesh::Surface s = mesh::icosphere(0, base.L0_nm * std::sin(2 * M_PI / 5));
    for (const Law& law : laws(base)) {
      Parameters p = only(law.p, Term::wlc);
      p.scale_plaquette = 1;
      const Energy e(s.topology, p, s.x);
      mesh::Points g;
      ASSERT_TRUE(e.evaluate(s.x, &g).feasible) << law.name;
      const double tension = core::make_link_law(p).tension(p.L0_nm);
      std::printf("[ stress-free ] %-24s icosahedron |force| / tension %.1e\n", law.name.c_str(),
                  g.cwiseAbs().maxCoeff() / tension);
      EXPECT_LT(g.cwiseAbs().maxCoeff(), 1e-10 * tension) << law.name;
      e.evaluate(1.05 * s.x, &g);  // but not a larger one
      EXPECT_GT(g.cwiseAbs().maxCoeff(), 1e-2 * tension) << law.name;
    }
  }
  // (2) A per-link reference on an irregular network is stationary under dilation.
  {
    const mesh::Surface s = mesh::decimate(mesh::icosphere(4, 3270.0), 900, 21);
    Parameters base;
    base.L0_nm = mean_link_length(s);
    base.p_nm = 0.1 * base.L0_nm;
    for (const Law& law : laws(base)) {
      Parameters p = law.p;
      p.scale_bending = p.scale_surface = p.scale_volume = 0;
      p.reference = core::Reference::per_link;
      const Energy e(s.topology, p, s.x);
      const double h = 1e-6;
      const double stress =
          (e.evaluate((1 + h) * s.x).total() - e.evaluate((1 - h) * s.x).total()) /
          (2 * h * e.evaluate(s.x)[Term::wlc]);
      std::printf("[ stress-free ] %-24s per-link dilation stress %.1e\n", law.name.c_str(),
                  std::abs(stress));
      EXPECT_LT(std::abs(stress), 1e-8) << law.name;
      // Each link's domain is its own stretch of the law's.
      for (int i : {0, 17, 333}) {
        const auto& l = s.topology.links()[i];
        const double L0i = (s.x.col(l[0]) - s.x.col(l[1])).norm();
        EXPECT_NEAR(e.link_lmax(i), L0i / p.L0_nm * core::make_link_law(p).max_length(),
                    1e-9 * e.link_lmax(i))
            << law.name;
      }
    }
  }
  // (3) The flat periodic patch at F = I.
  for (const Law& law : laws(Parameters{})) {
    auto W = [&](double a, double b, double g) {
      Eigen::Matrix2d F;
      F << std::exp(a), g, 0, std::exp(b);
      return core::patch_energy_density(law.p, F);
    };
    const double h = 1e-5, K = core::homogenized_moduli(law.p).K_uN_per_m.closed_form / 1000.0;
    EXPECT_LT(std::abs(W(h, 0, 0) - W(-h, 0, 0)) / (2 * h), 1e-6 * K) << law.name;
    EXPECT_LT(std::abs(W(0, h, 0) - W(0, -h, 0)) / (2 * h), 1e-6 * K) << law.name;
    EXPECT_LT(std::abs(W(0, 0, h) - W(0, 0, -h)) / (2 * h), 1e-6 * K) << law.name;
  }
}

TEST(LinkLaws, MeasuredModuliMatchTheClosedFormsWithEveryLaw) {
  for (double q : {1.0, 2.0}) {
    Parameters base;
    base.q = q;
    std::vector<Law> all = laws(base);
    // The softening table has a knot at L0 = 75 nm, where its V''' jumps (the interpolant is
    // C1 in the force): the moduli's central differences (strain step 1e-3) then err by O(h),
    // here 3e-4 on this very coarse table. With L0 between knots they agree to rounding again.
    Parameters between = all.back().p;
    between.L0_nm = 80;
    all.push_back({"tabulated softening L0=80", between});
    for (const Law& law : all) {
      const double tol = law.name == "tabulated softening" ? 5e-4 : 1e-6;
      const core::Moduli m = core::homogenized_moduli(law.p);
      std::printf("[ moduli ] q=%g %-24s mu %.4f (%.1e) K %.4f (%.1e) E %.4f nu %.4f uN/m\n", q,
                  law.name.c_str(), m.mu_uN_per_m.measured,
                  m.mu_uN_per_m.measured / m.mu_uN_per_m.closed_form - 1, m.K_uN_per_m.measured,
                  m.K_uN_per_m.measured / m.K_uN_per_m.closed_form - 1, m.E_uN_per_m.measured,
                  m.nu.measured);
      expect_agree(m.mu_uN_per_m, tol, law.name + " mu");
      expect_agree(m.K_uN_per_m, tol, law.name + " K");
      expect_agree(m.E_uN_per_m, tol, law.name + " E");
      expect_agree(m.nu, tol, law.name + " nu");
    }
  }
}

TEST(LinkLaws, CoarseGrainingKeepsTheModuliWithEveryLaw) {
  for (const Law& law : laws(Parameters{})) {
    const core::Moduli a = core::homogenized_moduli(law.p);
    for (double L0 : {150.0, 300.0}) {
      const Parameters c = law.p.coarse_grained(L0);
      const core::Moduli b = core::homogenized_moduli(c);
      EXPECT_NEAR(b.mu_uN_per_m.measured / a.mu_uN_per_m.measured, 1.0, 1e-6) << law.name;
      EXPECT_NEAR(b.K_uN_per_m.measured / a.K_uN_per_m.measured, 1.0, 1e-6) << law.name;
      // The same strain response: the law's curve is scaled on both axes.
      const auto wa = core::make_link_law(law.p), wb = core::make_link_law(c);
      const double r = L0 / law.p.L0_nm;
      EXPECT_NEAR(wb.max_length(), r * wa.max_length(), 1e-12 * wb.max_length()) << law.name;
      EXPECT_NEAR(wb.tension(1.6 * L0), r * wa.tension(1.6 * law.p.L0_nm),
                  1e-12 * wb.tension(1.6 * L0))
          << law.name;
    }
  }
}

TEST(LinkLaws, TabulatedWlcConvergesToTheWlcAtTheInterpolantsOrder) {
  // Tables sampled from the WLC on [0, 0.9 Lmax] with n intervals; errors over [0, 0.8 Lmax].
  const Parameters p;
  const core::kernels::Wlc wlc{kBT / p.p_nm, p.lmax_nm()};
  const mesh::Surface s = mesh::decimate(mesh::icosphere(4, 3270.0), 800, 7);
  // The network's own L0, by coarse-graining (which scales the table's axes to match).
  const Parameters net = only(p.coarse_grained(mean_link_length(s)), Term::wlc);
  const mesh::Points x = perturbed(s.x, 0.1 * net.L0_nm, 4);
  const double e_wlc = Energy(s.topology, net, s.x).evaluate(x)[Term::wlc];
  std::vector<double> ef, ev, es, enet;
  for (int n : {80, 160, 320, 640}) {
    Parameters t = p;
    t.link_law = LinkLaw::tabulated;
    t.link_table = wlc_table(p, n);
    const auto w = core::make_link_law(t);
    double df = 0, dv = 0, ds = 0;
    for (int i = 0; i <= 4000; ++i) {
      const double L = 0.8 * p.lmax_nm() * i / 4000;
      double f, k, f0, k0;
      const double V = w.eval(L, f, &k), V0 = wlc.eval(L, f0, &k0);
      df = std::max(df, std::abs(f - f0));
      dv = std::max(dv, std::abs(V - V0));
      ds = std::max(ds, std::abs(k - k0));
    }
    ef.push_back(df);
    ev.push_back(dv);
    es.push_back(ds);
    const Parameters tn = only(t.coarse_grained(net.L0_nm), Term::wlc);
    enet.push_back(std::abs(Energy(s.topology, tn, s.x).evaluate(x)[Term::wlc] / e_wlc - 1));
    std::printf(
        "[ table ] n = %3d, h = %6.3f nm: max error force %.2e pN, energy %.2e pN nm, "
        "stiffness %.2e pN/nm; network link energy %.2e relative\n",
        n, 0.9 * p.lmax_nm() / n, df, dv, ds, enet.back());
  }
  for (size_t i = 1; i < ef.size(); ++i) {
    const double of = std::log2(ef[i - 1] / ef[i]), ov = std::log2(ev[i - 1] / ev[i]);
    const double os = std::log2(es[i - 1] / es[i]), on = std::log2(enet[i - 1] / enet[i]);
    std::printf("[ table ] order: force %.2f, energy %.2f, stiffness %.2f, network %.2f\n", of, ov,
                os, on);
    // A monotone cubic with second-order slopes: force O(h^3), stiffness O(h^2); the energy, its
    // exact integral, O(h^4) on a uniform table (the slope errors telescope).
    EXPECT_NEAR(of, 3.0, 0.35);
    EXPECT_NEAR(os, 2.0, 0.35);
    EXPECT_NEAR(ov, 4.0, 0.5);
    EXPECT_GT(on, 3.0);
  }
  EXPECT_LT(enet.back(), 1e-6);
}

TEST(LinkLaws, DomainEndsAtTheLawsMaximumLength) {
  const Parameters base;
  const mesh::Surface s = mesh::icosphere(0, base.L0_nm * std::sin(2 * M_PI / 5));  // edge L0
  for (const Law& law : laws(base)) {
    const Energy e(s.topology, law.p, s.x);
    const double lmax = core::make_link_law(law.p).max_length();
    EXPECT_EQ(e.link_lmax(0), lmax) << law.name;
    // Every link has length f L0 in f x.
    const double f = lmax / base.L0_nm;
    EXPECT_TRUE(e.evaluate((1 - 1e-6) * f * s.x).feasible) << law.name;
    const auto bad = e.evaluate((1 + 1e-6) * f * s.x);
    EXPECT_FALSE(bad.feasible) << law.name;
    EXPECT_TRUE(std::isinf(bad.total())) << law.name;
    core::Hessian H;
    EXPECT_FALSE(e.hessian((1 + 1e-6) * f * s.x, H)) << law.name;
    const std::string why = core::describe_infeasibility(e, (1 + 1e-6) * f * s.x);
    EXPECT_THAT(why, HasSubstr("beyond Lmax")) << law.name;
    if (law.p.link_law != LinkLaw::wlc) {
      EXPECT_THAT(why, HasSubstr(to_string(law.p.link_law)));
    }
  }
}

TEST(LinkLaws, DefaultIsThePapersWlcUnchanged) {
  EXPECT_EQ(Parameters{}.link_law, LinkLaw::wlc);
  EXPECT_EQ(Parameters::tweezers().link_law, LinkLaw::wlc);
  EXPECT_EQ(Parameters::deflation().link_law, LinkLaw::wlc);
  // The link energy is the sum of Eq. 9 over the links, with the global and the per-link
  // reference (Lmax_i = 3.17 L0_i, the same p).
  const mesh::Surface s = mesh::decimate(mesh::icosphere(3, 1000.0), 400, 11);
  Parameters p = only(Parameters{}, Term::wlc);
  p.L0_nm = mean_link_length(s);
  p.p_nm = 0.1 * p.L0_nm;
  const mesh::Points x = perturbed(s.x, 0.1 * p.L0_nm, 2);
  auto eq9 = [&](double L, double lmax) {
    const double xx = L / lmax;
    return kBT * lmax / (4 * p.p_nm) * (3 * xx * xx - 2 * xx * xx * xx) / (1 - xx);
  };
  for (auto ref : {core::Reference::global, core::Reference::per_link}) {
    p.reference = ref;
    double sum = 0;
    for (const auto& l : s.topology.links()) {
      const double L0i = (s.x.col(l[0]) - s.x.col(l[1])).norm();
      const double lmax = ref == core::Reference::global ? p.lmax_nm() : p.lmax_ratio * L0i;
      sum += eq9((x.col(l[0]) - x.col(l[1])).norm(), lmax);
    }
    EXPECT_NEAR(Energy(s.topology, p, s.x).evaluate(x)[Term::wlc], sum, 1e-12 * sum);
  }
}

// ---- The table file and the parameters ----

TEST(LinkLaws, TableCsvIsReadStrictly) {
  // Columns in any order, extra columns ignored, blank lines skipped, spaces trimmed.
  const auto t = core::read_link_table_csv(test_support::write_temp(
      "good.csv", "force_pN,note,extension_nm\n0,start,0\n0.5, a , 10 \n\n1.25,b,25\n"));
  ASSERT_EQ(t->size(), 3);
  EXPECT_EQ(t->extension_nm(), (std::vector<double>{0, 10, 25}));
  EXPECT_EQ(t->force_pN(), (std::vector<double>{0, 0.5, 1.25}));
  EXPECT_DOUBLE_EQ(t->max_extension_nm(), 25);
  EXPECT_THAT(t->source(), HasSubstr("good.csv"));

  struct Bad {
    const char *name, *text, *where, *what;
  };
  const Bad cases[] = {
      {"empty.csv", "", "empty.csv:", "empty file"},
      {"nocol.csv", "extension_nm,f\n0,0\n", "nocol.csv:1:", "force_pN"},
      {"twice.csv", "extension_nm,force_pN,force_pN\n0,0,0\n", "twice.csv:1:", "twice"},
      {"word.csv", "extension_nm,force_pN\n0,0\n10,abc\n", "word.csv:3:", "'abc'"},
      {"tail.csv", "extension_nm,force_pN\n0,0\n10x,1\n", "tail.csv:3:", "'10x'"},
      {"inf.csv", "extension_nm,force_pN\n0,0\n10,inf\n", "inf.csv:3:", "finite"},
      {"short.csv", "extension_nm,force_pN\n0,0\n10\n", "short.csv:3:", "no value for 'force_pN'"},
      {"start.csv", "extension_nm,force_pN\n5,0\n10,1\n", "start.csv:2:", "first extension"},
      {"order.csv", "extension_nm,force_pN\n0,0\n10,1\n\n10,2\n", "order.csv:5:", "line 3"},
      {"back.csv", "extension_nm,force_pN\n0,0\n10,1\n8,2\n", "back.csv:4:", "strictly increase"},
      {"one.csv", "extension_nm,force_pN\n0,0\n", "one.csv:", "at least two"},
  };
  for (const Bad& b : cases) {
    const std::string path = test_support::write_temp(b.name, b.text);
    const std::string msg = error_of([&] { core::read_link_table_csv(path); });
    EXPECT_THAT(msg, HasSubstr(std::string(b.where))) << b.name;
    EXPECT_THAT(msg, HasSubstr(path)) << b.name;
    EXPECT_THAT(msg, HasSubstr(std::string(b.what))) << b.name;
  }
  const std::string missing = test_support::temp_path("nope.csv");
  EXPECT_THAT(error_of([&] { core::read_link_table_csv(missing); }),
              HasSubstr(missing + ": cannot open"));
  // Tables built in code are checked the same way, by row.
  EXPECT_THAT(error_of([] {
                LinkTable({0, 2, 2}, {0, 1, 2}, "mine");
              }),
              HasSubstr("mine: row 3: extension 2 nm does not exceed"));
  EXPECT_THAT(error_of([] { LinkTable({0, 1}, {0, NAN}, "mine"); }), HasSubstr("mine: row 2"));
  EXPECT_THAT(error_of([] { LinkTable({0}, {0}, "mine"); }), HasSubstr("at least two"));
}

TEST(LinkLaws, ValidateRejectsBadLawParametersByName) {
  struct Case {
    std::function<void(Parameters&)> set;
    const char* name;
  };
  const Case cases[] = {
      {[](Parameters& p) { p.fene_k_pN_per_nm = -1; }, "parameter fene_k"},
      {[](Parameters& p) { p.fene_k_pN_per_nm = NAN; }, "parameter fene_k"},
      {[](Parameters& p) { p.hardening_onset_ratio = 0; }, "parameter hardening_onset"},
      {[](Parameters& p) { p.hardening_onset_ratio = 3.2; }, "parameter hardening_onset"},
      {[](Parameters& p) { p.hardening_beta = -0.5; }, "parameter hardening_beta"},
      {[](Parameters& p) { p.hardening_exponent = 2; }, "parameter hardening_exponent"},
      {[](Parameters& p) { p.hardening_exponent = 13; }, "parameter hardening_exponent"},
      {[](Parameters& p) { p.link_table_scale = 0; }, "parameter link_table_scale"},
      {[](Parameters& p) { p.link_law = LinkLaw::tabulated; }, "parameter link_table is not set"},
      {[](Parameters& p) {
         p.link_law = LinkLaw::tabulated;
         p.link_table = std::make_shared<const LinkTable>(std::vector<double>{0, 50},
                                                          std::vector<double>{0, 1}, "t50");
       },
       "parameter L0"},
      {[](Parameters& p) {
         p.link_law = LinkLaw::tabulated;
         p.link_table = std::make_shared<const LinkTable>(std::vector<double>{0, 50, 100},
                                                          std::vector<double>{0, -1, 1}, "neg");
       },
       "parameter link_table (neg)"},
  };
  const mesh::Surface s = mesh::icosphere(1, 1000.0);
  for (const Case& c : cases) {
    Parameters p;
    c.set(p);
    EXPECT_THAT(error_of([&] { p.validate(); }), HasSubstr(c.name));
    EXPECT_THAT(error_of([&] { Energy(s.topology, p, s.x); }), HasSubstr(c.name));
  }
  for (LinkLaw l : {LinkLaw::wlc, LinkLaw::fene, LinkLaw::wlc_hardening, LinkLaw::tabulated})
    EXPECT_EQ(core::link_law_from_string(to_string(l)), l);
  EXPECT_FALSE(core::link_law_from_string("worm").has_value());
}
