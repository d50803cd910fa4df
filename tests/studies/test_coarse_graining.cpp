// The coarse-graining rule (studies::needs_coarse_graining, docs/model.md "Coarse-graining"):
// decided by the network's mean link length against L0, not by its number of vertices. The
// paper's 28,673-vertex network keeps L0 = 75 nm; a 28,673-vertex network of another size is
// coarse-grained to its own links and keeps the paper's moduli.
#include <gtest/gtest.h>

#include <cmath>

#include "core/moduli.hpp"
#include "mesh/generators.hpp"
#include "studies/network.hpp"

using namespace erythro;
using studies::needs_coarse_graining;

TEST(CoarseGraining, TheRuleIsTheMeanLinkAgainstL0WithinFivePercent) {
  EXPECT_EQ(studies::kCoarseGrainTolerance, 0.05);
  EXPECT_FALSE(needs_coarse_graining(75.0, 75.0));
  EXPECT_FALSE(needs_coarse_graining(75.0 * 1.049, 75.0));
  EXPECT_FALSE(needs_coarse_graining(75.0 * 0.951, 75.0));
  EXPECT_TRUE(needs_coarse_graining(75.0 * 1.051, 75.0));
  EXPECT_TRUE(needs_coarse_graining(75.0 * 0.949, 75.0));
  // Against the parameters' L0, whatever it is.
  EXPECT_FALSE(needs_coarse_graining(540.0, 540.0));
  EXPECT_TRUE(needs_coarse_graining(75.0, 540.0));
}

TEST(CoarseGraining, PaperNetworkKeepsL0AndOtherSizesOfItAreCoarseGrained) {
  const mesh::Surface paper = studies::paper_network();
  ASSERT_EQ(paper.topology.num_vertices(), 28673);
  // The paper's construction on the R = 3.27 um sphere: 57,342 plaquettes share 134.4 um^2,
  // 2,343 nm^2 each, the area of an equilateral triangle of side 73.6 nm; its random links
  // average a little more (docs/cli.md: 1.024 L0).
  const double mean = studies::mean_link_length(paper);
  EXPECT_NEAR(mean / 75.0, 1.024, 0.005);
  EXPECT_FALSE(needs_coarse_graining(mean, 75.0));
  // The same 28,673 vertices on a cell 1.3 or 0.8 times the size (a file of another scale, or a
  // cell of another area): links of 1.3 and 0.8 times the length, so L0 follows them. The old
  // rule, "coarse-grain unless 28,673 vertices", kept L0 = 75 nm for both.
  for (const double scale : {1.3, 0.8}) {
    mesh::Surface s = paper;
    s.x *= scale;
    const double m = studies::mean_link_length(s);
    EXPECT_NEAR(m / mean, scale, 1e-12);
    EXPECT_TRUE(needs_coarse_graining(m, 75.0)) << scale;
    // Coarse-grained to its links, the network keeps the paper's moduli (mu and K scale as
    // kBT/(p L0) at fixed Lmax/L0, and p L0 is kept).
    const core::Parameters p = core::Parameters::tweezers().coarse_grained(m);
    const core::Moduli cg = core::homogenized_moduli(p);
    const core::Moduli paper_moduli = core::homogenized_moduli(core::Parameters::tweezers());
    EXPECT_NEAR(p.L0_nm, 75.0 * 1.024 * scale, 0.005 * 75.0 * scale);
    EXPECT_NEAR(cg.mu_uN_per_m.closed_form / paper_moduli.mu_uN_per_m.closed_form, 1.0, 1e-12);
    EXPECT_NEAR(cg.K_uN_per_m.closed_form / paper_moduli.K_uN_per_m.closed_form, 1.0, 1e-12);
  }
  // The undecimated level-6 icosahedron network: 40,962 vertices, links of 0.82 L0.
  const mesh::Surface ico = mesh::icosphere(6, 3270.0);
  EXPECT_NEAR(studies::mean_link_length(ico) / 75.0, 0.82, 0.01);
  EXPECT_TRUE(needs_coarse_graining(studies::mean_link_length(ico), 75.0));
}

TEST(CoarseGraining, GeneratedNetworksFollowTheRule) {
  // The default network (the paper's) keeps the parameters; the 500-vertex one of the study
  // tests (links of ~580 nm) is coarse-grained; a scene's coarse_grain overrides either way.
  studies::NetworkSpec spec;
  spec.shape = "sphere";
  const studies::StartNetwork paper = studies::make_network(spec);
  EXPECT_FALSE(paper.coarse_grain);
  EXPECT_NEAR(paper.mean_link_nm / 75.0, 1.024, 0.005);
  // Against another L0 the same network is coarse-grained: the rule compares with the
  // parameters the study runs with.
  EXPECT_TRUE(studies::make_network(spec, 100.0).coarse_grain);
  spec.coarse_grain = true;
  EXPECT_TRUE(studies::make_network(spec).coarse_grain);
  spec = {};
  spec.level = 3;
  spec.vertices = 500;
  spec.seed = 2;
  const studies::StartNetwork small = studies::make_network(spec);
  EXPECT_TRUE(small.coarse_grain);
  EXPECT_GT(small.mean_link_nm, 500.0);
  spec.coarse_grain = false;
  EXPECT_FALSE(studies::make_network(spec).coarse_grain);
}
