// The parameter table (studies/parameter_settings.hpp): the order of application that
// docs/cli.md states, errors that name the key or the scene line, and the docs' table generated
// from it; and a study's settings table (studies/settings.hpp), read from a scene and checked.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "base/error.hpp"
#include "studies/calibration.hpp"
#include "studies/deflation.hpp"
#include "studies/fig4.hpp"
#include "studies/generate.hpp"
#include "studies/md_check.hpp"
#include "studies/md_study.hpp"
#include "studies/parameter_settings.hpp"
#include "studies/relax_study.hpp"
#include "studies/scene.hpp"
#include "studies/stretch.hpp"

namespace {

using erythro::Error;
using erythro::studies::ParameterOverrides;
using erythro::studies::resolve_parameters;
using erythro::studies::Scene;
using ::testing::HasSubstr;

std::string error_of(const Scene& scene, const ParameterOverrides& given, bool network = true) {
  try {
    resolve_parameters(scene, given, "tweezers", network);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ParameterSettings, PresetThenL0KeepingPOverL0ThenTheRest) {
  // Deflation: p = 0.075 L0. L0 = 100 alone gives p = 7.5; with p given, p is p.
  const auto a = resolve_parameters({}, {{"preset", std::string("deflation")}, {"L0", 100.0}});
  EXPECT_DOUBLE_EQ(a.p_nm, 7.5);
  EXPECT_DOUBLE_EQ(a.k_bend_kBT, 69);
  const auto b = resolve_parameters({}, {{"L0", 100.0}, {"p", 5.0}});
  EXPECT_DOUBLE_EQ(b.p_nm, 5.0);
  // scale_inplane sets both in-plane scales; an explicit scale_wlc overrides its own.
  const auto c = resolve_parameters({}, {{"scale_inplane", 0.5}, {"scale_wlc", 2.0}});
  EXPECT_DOUBLE_EQ(c.scale_wlc, 2.0);
  EXPECT_DOUBLE_EQ(c.scale_plaquette, 0.5);
}

TEST(ParameterSettings, GivenValuesOverrideTheSceneWhichOverridesThePreset) {
  const Scene scene = Scene::parse(
      "study = \"relax\"\n[parameters]\npreset = \"deflation\"\nk_bend = 300\ntheta0 = 2\n",
      "s.toml");
  const auto p = resolve_parameters(scene, {{"theta0", 0.5}});
  EXPECT_DOUBLE_EQ(p.k_bend_kBT, 300);
  EXPECT_DOUBLE_EQ(p.theta0_deg, 0.5);
  EXPECT_DOUBLE_EQ(p.p_nm, 5.625);
}

TEST(ParameterSettings, ErrorsNameTheKeyOrTheSceneLine) {
  EXPECT_THAT(error_of({}, {{"kbend", 1.0}}),
              HasSubstr("unknown parameter 'kbend' (known: preset, L0, "));
  EXPECT_THAT(error_of({}, {{"k_bend", std::string("soft")}}),
              HasSubstr("parameter k_bend must be a number"));
  EXPECT_THAT(error_of({}, {{"link_law", std::string("hooke")}}),
              HasSubstr("must be wlc, fene, wlc_hardening or tabulated, not \"hooke\""));
  EXPECT_THAT(error_of({}, {{"hardening_exponent", 4.5}}), HasSubstr("must be an integer"));
  EXPECT_THAT(error_of({}, {{"k_bend", -1.0}}), HasSubstr("parameter k_bend = -1 is out of range"));
  EXPECT_THAT(error_of({}, {{"area", 1e8}}, false), HasSubstr("parameter area does not enter"));
  const Scene scene =
      Scene::parse("study = \"relax\"\n[parameters]\nk_bend = 10\nq = -2\n", "s.toml");
  EXPECT_THAT(error_of(scene, {}), HasSubstr("s.toml:4: parameter q = -2 is out of range"));
  // A scene's scale_inplane is validated as the scale it sets.
  const Scene inplane =
      Scene::parse("study = \"relax\"\n[parameters]\nscale_inplane = -1\n", "s.toml");
  EXPECT_THAT(error_of(inplane, {}), HasSubstr("s.toml:3: parameter scale_wlc = -1"));
}

// docs/cli.md holds each generated table between its markers "<!-- NAME: begin -->" and
// "<!-- NAME: end -->". On a mismatch the expected text is written to NAME.md (in the test's
// working directory) to paste.
void expect_docs_table(const std::string& name, const std::string& expected) {
  std::ifstream in(ERYTHRO_SOURCE_DIR "/docs/cli.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string docs = ss.str();
  const std::string begin = "<!-- " + name + ": begin -->\n", end = "<!-- " + name + ": end -->";
  const size_t a = docs.find(begin), b = docs.find(end);
  ASSERT_NE(a, std::string::npos) << "docs/cli.md lacks the marker " << begin;
  ASSERT_NE(b, std::string::npos) << "docs/cli.md lacks the marker " << end;
  const std::string table = docs.substr(a + begin.size(), b - a - begin.size());
  if (table != expected) std::ofstream(name + ".md") << expected;
  EXPECT_EQ(table, expected) << "docs/cli.md's " << name << " differs from the code's; the "
                             << "code's is in " << name << ".md";
}

TEST(ParameterSettings, DocsTableIsTheTable) {
  expect_docs_table("parameter table", erythro::studies::parameter_table_markdown());
}

TEST(StudySettings, DocsTablesAreTheTables) {
  using namespace erythro::studies;
  expect_docs_table("stretch settings", settings_markdown(stretch_settings(), "stretch"));
  expect_docs_table("deflate settings", settings_markdown(deflate_settings(), "deflate"));
  expect_docs_table("calibrate settings", settings_markdown(calibration_settings(), "calibrate"));
  expect_docs_table("relax settings", settings_markdown(relax_run_settings(), ""));
  expect_docs_table("fig4 settings", settings_markdown(fig4_settings(), ""));
  expect_docs_table("md settings", settings_markdown(md_settings(), "md"));
  expect_docs_table("md-check settings", settings_markdown(md_check_settings(), "md_check"));
  expect_docs_table("generate settings", settings_markdown(generate_settings(), ""));
  expect_docs_table("stopping settings", settings_markdown(stopping_settings(), "<study>"));
}

// The table's reader: scene keys checked against their ranges and choices at their line.
TEST(StudySettings, SceneKeysAreReadAndChecked) {
  using namespace erythro::studies;
  StretchSettings s;
  read_settings(stretch_settings(),
                Scene::parse("study = \"stretch\"\n[stretch]\nsteps = 4\nsnapshots_pN = [50, "
                             "100]\nplot = false\n",
                             "s.toml"),
                "stretch", s);
  EXPECT_EQ(s.steps, 4);
  EXPECT_EQ(s.snapshots_pN, (std::vector<double>{50, 100}));
  EXPECT_FALSE(s.plot);
  EXPECT_EQ(s.force_max_pN, 200);
  auto error = [](const std::string& text) -> std::string {
    StretchSettings t;
    try {
      read_settings(stretch_settings(), Scene::parse(text, "s.toml"), "stretch", t);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_THAT(error("study = \"stretch\"\n[stretch]\nsteps = 0\n"),
              HasSubstr("s.toml:3: stretch.steps must be in [1, 100000], not 0"));
  EXPECT_THAT(error("study = \"stretch\"\n[stretch]\n\nforce_max_pN = -5\n"),
              HasSubstr("s.toml:4: stretch.force_max_pN must be positive, not -5"));
  EXPECT_THAT(error("study = \"stretch\"\n[stretch]\nbending_models = [\"eq4\", \"eq5\"]\n"),
              HasSubstr("s.toml:3: stretch.bending_models: unknown value 'eq5' (eq4, eq15)"));
  EXPECT_THAT(error("study = \"stretch\"\n[stretch]\nsolver = \"cg\"\n"),
              HasSubstr("unknown value 'cg' (newton, lbfgs, fire, cgmd)"));
}

// A table over several scene tables (generate's keys name theirs: "start.from"): each key read
// from its table and checked at its line, the JSON nested by table, and a key that has no effect
// on these settings (a morph key on the sphere) left out of it.
TEST(StudySettings, KeysQualifiedByTheirSceneTable) {
  using namespace erythro::studies;
  const Scene scene = Scene::parse(
      "study = \"generate\"\nname = \"n\"\n[start]\ndelete = 5\n[schedule]\nkT_start = 0.5\n"
      "[surface]\nshape = \"sphere\"\nmorph_end = 0.5\n",
      "g.toml");
  const GenerateStudy g = GenerateStudy::from_scene(scene);
  EXPECT_EQ(g.settings.delete_count, 5);
  EXPECT_EQ(g.settings.kT_start, 0.5);
  EXPECT_EQ(g.settings.morph_end, 0.5);
  const nlohmann::json j = g.to_json();
  EXPECT_EQ(j["name"], "n");
  EXPECT_EQ(j["start"]["delete"], 5);
  EXPECT_EQ(j["schedule"]["kT_start"].get<double>(), 0.5);
  EXPECT_FALSE(j["surface"].contains("morph_end"));
  EXPECT_EQ(j["surface"]["radius_end_nm"].get<double>(), 3270);
  EXPECT_GT(j["liquid"]["sigma_nm"].get<double>(), 0);  // resolved: the LJ sigma of a0
  auto error = [](const std::string& text) -> std::string {
    try {
      GenerateStudy::from_scene(Scene::parse(text, "g.toml")).to_json();
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_THAT(error("study = \"generate\"\n[schedule]\n\ndt_tau = 0.5\n"),
              HasSubstr("g.toml:4: schedule.dt_tau must be in (0, 0.1), not 0.5"));
  EXPECT_THAT(error("study = \"generate\"\n[start]\nfrom = \"disk\"\n"),
              HasSubstr("g.toml:3: start.from: unknown value 'disk' (icosahedron, network, mesh)"));
  EXPECT_THAT(error("study = \"generate\"\n[liquid]\nlattice_constant_nm = 0\nsigma_nm = 60\n"),
              HasSubstr("exclude each other"));
}

// The cache key of a scene's network is a hash of its resolved settings; the settings table
// keeps the key of every network generated before it (here the paper's Fig. 2 a).
TEST(StudySettings, GenerateCacheKeyIsUnchanged) {
  using namespace erythro::studies;
  ::setenv("ERYTHRO_CACHE_DIR", "/nonexistent-cache", 1);
  const GenerateStudy g =
      GenerateStudy::from_scene(Scene::read(ERYTHRO_SOURCE_DIR "/studies/scenes/fig2a.toml"));
  EXPECT_EQ(network_cache_file(g), "/nonexistent-cache/networks/fig2a-ac3fe422f32c4436.ply");
  ::unsetenv("ERYTHRO_CACHE_DIR");
}

}  // namespace
