// The mixed derivatives d(dF/dx)/d theta of core/parameter_derivatives.hpp against central
// differences of the Energy's own gradient in theta, at fixed positions off equilibrium, for
// both references and both bending models.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "base/error.hpp"
#include "core/energy.hpp"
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

// max over the parameters of ||analytic - central difference|| / ||analytic||.
void expect_matches_differences(const mesh::Surface& s, const core::Parameters& p,
                                const mesh::Points& x, const char* what) {
  const core::Energy e(s.topology, p, s.x);
  for (const std::string& name : core::model_parameter_names()) {
    const ModelParameter m = *core::model_parameter_from_string(name);
    const mesh::Points analytic = core::parameter_gradient(e, s.x, x, m);
    core::Parameters plus = p, minus = p;
    const double v = core::value_of(plus, m), h = 1e-4 * std::max(std::abs(v), 1.0);
    core::value_of(plus, m) = v + h;
    core::value_of(minus, m) = v - h;
    const mesh::Points fd = (gradient_at(s, plus, x) - gradient_at(s, minus, x)) / (2 * h);
    ASSERT_GT(analytic.norm(), 0) << what << ": " << name;
    std::printf("%-22s %-10s %.1e\n", what, name.c_str(), (analytic - fd).norm() / analytic.norm());
    EXPECT_LT((analytic - fd).norm(), 1e-6 * analytic.norm()) << what << ": " << name;
  }
}
}  // namespace

TEST(ParameterDerivatives, MatchCentralDifferencesOfTheGradient) {
  const auto n = erythro::test_support::small_network(3);
  const double l = erythro::test_support::mean_link_length(n.s);
  const mesh::Points x = erythro::test_support::perturbed(n.s.x, 0.05 * l, 7);
  for (const auto reference : {core::Reference::global, core::Reference::per_link})
    for (const auto bending : {core::BendingModel::eq4, core::BendingModel::eq15}) {
      core::Parameters p = n.p;
      p.reference = reference;
      p.bending = bending;
      p.theta0_deg = 3;  // both parts of the theta0 derivative matter
      // Off the reference area and volume, so that the constraints' gradients are not zero.
      p.area_desired_nm2 = 0.97 * mesh::total_area(n.s.topology, n.s.x);
      p.volume_desired_nm3 = 0.9 * mesh::enclosed_volume(n.s.topology, n.s.x);
      expect_matches_differences(
          n.s, p, x,
          (std::string(core::to_string(reference)) + ", " + core::to_string(bending)).c_str());
    }
}

TEST(ParameterDerivatives, PersistenceLengthOfTheHardeningLaw) {
  const auto n = erythro::test_support::small_network(3);
  core::Parameters p = n.p;
  p.link_law = core::LinkLaw::wlc_hardening;
  const mesh::Points x = erythro::test_support::perturbed(n.s.x, 3.0, 7);
  const core::Energy e(n.s.topology, p, n.s.x);
  const mesh::Points analytic = core::parameter_gradient(e, n.s.x, x, ModelParameter::p);
  core::Parameters plus = p, minus = p;
  const double h = 1e-4 * p.p_nm;
  plus.p_nm += h, minus.p_nm -= h;
  const mesh::Points fd = (gradient_at(n.s, plus, x) - gradient_at(n.s, minus, x)) / (2 * h);
  EXPECT_LT((analytic - fd).norm(), 1e-6 * analytic.norm());
}

TEST(ParameterDerivatives, LawsWithoutTheParameter) {
  const auto n = erythro::test_support::small_network(3);
  core::Parameters p = n.p;
  p.link_law = core::LinkLaw::fene;
  p.fene_k_pN_per_nm = 0.004;  // given: p does not enter
  const core::Energy e(n.s.topology, p, n.s.x);
  EXPECT_EQ(core::parameter_gradient(e, n.s.x, n.s.x, ModelParameter::p).norm(), 0.0);
  EXPECT_THROW(core::parameter_gradient(e, n.s.x, n.s.x, ModelParameter::lmax_ratio),
               erythro::Error);
  EXPECT_FALSE(core::model_parameter_from_string("persistence").has_value());
}
