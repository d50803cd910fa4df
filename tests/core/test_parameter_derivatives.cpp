// The mixed derivatives d(dF/dx)/d theta of core/parameter_derivatives.hpp against central
// differences of the Energy's own gradient in theta, at fixed positions off equilibrium, for
// both references and both bending models.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "base/error.hpp"
#include "core/energy.hpp"
#include "core/link_table.hpp"
#include "core/parameter_derivatives.hpp"
#include "networks.hpp"

namespace core = erythro::core;
namespace mesh = erythro::mesh;
using core::ModelParameter;

namespace {
mesh::Points gradient_at(const mesh::Surface& s, const core::Parameters& p, const mesh::Points& x) {
  const core::Energy e(s.topology, p, s.x);
  mesh::Points g;
  EXPECT_TRUE(e.evaluate(x, &g).feasible);
  return g;
}

core::EnergyTerms terms_at(const mesh::Surface& s, const core::Parameters& p,
                           const mesh::Points& x) {
  return core::Energy(s.topology, p, s.x).evaluate(x);
}

// ||analytic - central difference|| / ||analytic|| for every continuous parameter (the
// hardening exponent, an integer, is checked against its law in test_link_laws); a parameter
// the energy does not depend on must give zeros both ways.
void expect_matches_differences(const mesh::Surface& s, const core::Parameters& p,
                                const mesh::Points& x, const std::string& what) {
  const core::Energy e(s.topology, p, s.x);
  for (const std::string& name : core::model_parameter_names()) {
    const ModelParameter m = *core::model_parameter_from_string(name);
    if (core::is_integer(m)) continue;
    const mesh::Points analytic = core::parameter_gradient(e, s.x, x, m);
    core::Parameters plus = p, minus = p;
    const double v = core::value_of(p, m), h = 1e-4 * std::max(std::abs(v), 1.0);
    core::set_value(plus, m, v + h);
    core::set_value(minus, m, v - h);
    const mesh::Points fd = (gradient_at(s, plus, x) - gradient_at(s, minus, x)) / (2 * h);
    const double scale = gradient_at(s, p, x).norm() / std::max(std::abs(v), 1.0);
    if (fd.norm() < 1e-9 * scale) {
      EXPECT_LT(analytic.norm(), 1e-9 * scale) << what << ": " << name;
      continue;
    }
    std::printf("%-34s %-16s %.1e\n", what.c_str(), name.c_str(),
                (analytic - fd).norm() / analytic.norm());
    EXPECT_LT((analytic - fd).norm(), 1e-6 * analytic.norm()) << what << ": " << name;
    // Each term's dE/dtheta against the difference of its energy.
    const core::EnergyTerms dE = core::parameter_derivative(e, s.x, x, m).energy;
    const core::EnergyTerms ep = terms_at(s, plus, x), em = terms_at(s, minus, x);
    for (int t = 0; t < core::kNumTerms; ++t) {
      const double fd_t = (ep.value[t] - em.value[t]) / (2 * h);
      const double size = std::abs(terms_at(s, p, x).value[t]) / std::max(std::abs(v), 1.0);
      EXPECT_NEAR(dE.value[t], fd_t, 1e-6 * std::abs(fd_t) + 1e-10 * size)
          << what << ": " << name << ", " << core::to_string(static_cast<core::Term>(t));
    }
  }
}

// The laws of core/link_laws.hpp, each with the parameters that reach it off their defaults.
std::vector<std::pair<std::string, core::Parameters>> laws(const core::Parameters& base) {
  std::vector<std::pair<std::string, core::Parameters>> v = {{"wlc", base}};
  core::Parameters p = base;
  p.link_law = core::LinkLaw::fene;
  v.push_back({"fene matched", p});
  p.fene_k_pN_per_nm = 0.004;
  v.push_back({"fene k", p});
  p = base;
  p.link_law = core::LinkLaw::wlc_hardening;
  p.hardening_onset_ratio = 0.8;  // below L0: the hardening reaches C_q too
  p.hardening_beta = 50;
  v.push_back({"hardening", p});
  p = base;
  p.link_law = core::LinkLaw::tabulated;
  std::vector<double> e, f;
  const auto wlc = core::make_link_law(base);
  for (int k = 0; k <= 60; ++k) {
    e.push_back(0.95 * wlc.max_length() * k / 60);
    f.push_back(wlc.tension(e.back()) * (1 + 0.2 * e.back() / wlc.max_length()));
  }
  p.link_table = std::make_shared<const core::LinkTable>(e, f, "test");
  p.link_table_scale = 1.1;
  v.push_back({"tabulated", p});
  return v;
}
}  // namespace

TEST(ParameterDerivatives, MatchCentralDifferencesOfTheGradient) {
  const auto n = erythro::test_support::small_network(3);
  const double l = erythro::test_support::mean_link_length(n.s);
  const mesh::Points x = erythro::test_support::perturbed(n.s.x, 0.05 * l, 7);
  for (const auto reference : {core::Reference::global, core::Reference::per_link})
    for (const auto& [law, base] : laws(n.p))
      for (const auto bending : {core::BendingModel::eq4, core::BendingModel::eq15}) {
        if (law != "wlc" && bending == core::BendingModel::eq15) continue;  // one law suffices
        core::Parameters p = base;
        p.reference = reference;
        p.bending = bending;
        p.theta0_deg = 3;  // both parts of the theta0 derivative matter
        p.q = 1.3;         // q = 1 takes a shortcut in the plaquette kernel
        p.scale_wlc = p.scale_plaquette = 0.9;
        p.scale_bending = 1.2;
        // Off the reference area and volume, so that the constraints' gradients are not zero.
        p.area_desired_nm2 = 0.97 * mesh::total_area(n.s.topology, n.s.x);
        p.volume_desired_nm3 = 0.9 * mesh::enclosed_volume(n.s.topology, n.s.x);
        expect_matches_differences(
            n.s, p, x,
            std::string(core::to_string(reference)) + ", " + law + ", " + core::to_string(bending));
      }
}

TEST(ParameterDerivatives, IntegerExponentAndUnequalInPlaneScales) {
  const auto n = erythro::test_support::small_network(3);
  core::Parameters p = n.p;
  p.link_law = core::LinkLaw::wlc_hardening;
  p.hardening_onset_ratio = 0.8;
  const mesh::Points x = erythro::test_support::perturbed(n.s.x, 3.0, 7);
  const core::Energy e(n.s.topology, p, n.s.x);
  // The exponent reaches the links stretched beyond the onset, and C_q.
  EXPECT_GT(core::parameter_gradient(e, n.s.x, x, ModelParameter::hardening_exponent).norm(), 0);
  EXPECT_THROW(core::set_value(p, ModelParameter::hardening_exponent, 4.5), erythro::Error);
  core::set_value(p, ModelParameter::hardening_exponent, 5);
  EXPECT_EQ(p.hardening_exponent, 5);
  p.scale_plaquette = 0.5;
  const core::Energy unequal(n.s.topology, p, n.s.x);
  EXPECT_THROW(core::parameter_gradient(unequal, n.s.x, x, ModelParameter::scale_inplane),
               erythro::Error);
}

TEST(ParameterDerivatives, LawsWithoutTheParameter) {
  const auto n = erythro::test_support::small_network(3);
  core::Parameters p = n.p;
  p.link_law = core::LinkLaw::fene;
  p.fene_k_pN_per_nm = 0.004;  // given: p does not enter
  const core::Energy e(n.s.topology, p, n.s.x);
  const mesh::Points x = erythro::test_support::perturbed(n.s.x, 3.0, 7);
  EXPECT_EQ(core::parameter_gradient(e, n.s.x, x, ModelParameter::p).norm(), 0.0);
  EXPECT_EQ(core::parameter_gradient(e, n.s.x, x, ModelParameter::hardening_beta).norm(), 0.0);
  EXPECT_FALSE(core::model_parameter_from_string("persistence").has_value());
}
