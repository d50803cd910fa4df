#include "studies/generate.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "base/atomic_file.hpp"
#include "base/error.hpp"
#include "core/moduli.hpp"
#include "core/parameters.hpp"
#include "mesh/generators.hpp"
#include "mesh/io.hpp"
#include "mesh/network_stats.hpp"
#include "studies/interrupt.hpp"
#include "studies/network.hpp"

namespace erythro::studies {

const std::vector<Setting<GenerateSettings>>& generate_settings() {
  using S = GenerateSettings;
  // Keys that enter the network only with one start, liquid or surface (settings_json leaves
  // the others out, and with them out of the cache key).
  using Applies = bool (*)(const S&);
  static constexpr Applies icosahedron = [](const S& s) { return s.start == "icosahedron"; };
  static constexpr Applies from_network = [](const S& s) { return s.start == "network"; };
  static constexpr Applies from_mesh = [](const S& s) { return s.start == "mesh"; };
  static constexpr Applies lj = [](const S& s) {
    return s.potential == "lennard_jones" || s.potential == "lj";
  };
  static constexpr Applies sw = [](const S& s) { return !lj(s); };
  static constexpr Applies sphere = [](const S& s) { return s.shape == "sphere"; };
  static constexpr Applies morph = [](const S& s) { return s.shape == "morph"; };
  static constexpr Applies on_mesh = [](const S& s) { return s.shape == "mesh"; };
  ERYTHRO_SETTINGS_TABLE(
      static const std::vector<Setting<S>> table = {
          {.key = "name",
           .member = &S::name,
           .help = "the network's name in outputs and the cache (none: the scene file's name)"},
          {.key = "start.from",
           .member = &S::start,
           .help = "the particles: the icosahedron network, the network of another generate "
                   "scene, or a mesh file",
           .choices = {"icosahedron", "network", "mesh"}},
          {.key = "start.icosahedron_level",
           .member = &S::icosahedron_level,
           .help = "icosahedron level (6: 40,962 vertices)",
           .lo = 1,
           .hi = 8,
           .applies = icosahedron},
          {.key = "start.network",
           .member = &S::start_network,
           .help = "with from = network: a generate scene (its network from the cache, or "
                   "generated first)",
           .is_file = true,
           .applies = from_network},
          {.key = "start.mesh",
           .member = &S::start_mesh,
           .help = "with from = mesh: the network file (.off, .ply, .obj, .stl, .vtk, .vtp)",
           .is_file = true,
           .applies = from_mesh},
          {.key = "start.delete",
           .member = &S::delete_count,
           .help = "vertices of the start deleted at random, the rest retriangulated (the paper: "
                   "12,289 of 40,962)",
           .lo = 0},
          {.key = "start.seed",
           .flag = "--seed",
           .member = &S::seed,
           .help = "seed of the deletions and the thermostat"},
          {.key = "liquid.potential",
           .member = &S::potential,
           .help = "the liquid (docs/model.md)",
           .choices = {"lennard_jones", "stillinger_weber", "lj", "sw"}},
          {.key = "liquid.lattice_constant_nm",
           .member = &S::lattice_constant_nm,
           .unit = "nm",
           .help = "the triangular lattice constant a0 (sigma follows; 0: from the start's "
                   "density)",
           .lo = 0},
          {.key = "liquid.lj_cutoff_sigma",
           .member = &S::lj_cutoff_sigma,
           .unit = "sigma",
           .help = "cutoff of the cut and shifted Lennard-Jones potential",
           .lo = 0,
           .lo_open = true,
           .applies = lj},
          {.key = "liquid.sigma_nm",
           .member = &S::sigma_nm,
           .unit = "nm",
           .help = "sigma of either liquid (0: the Lennard-Jones sigma of lattice_constant_nm; "
                   "excludes lattice_constant_nm = 0)",
           .lo = 0},
          {.key = "liquid.sw_lambda",
           .member = &S::sw_lambda,
           .help = "Stillinger-Weber triplet strength lambda",
           .lo = 0,
           .applies = sw},
          {.key = "liquid.sw_theta0_deg",
           .member = &S::sw_theta0_deg,
           .unit = "deg",
           .help = "Stillinger-Weber preferred bond angle theta0 (silicon's tetrahedral angle; the "
                   "paper's degree-4 and degree-3 networks: 90)",
           .lo = 0,
           .hi = 180,
           .applies = sw},
          {.key = "surface.shape",
           .member = &S::shape,
           .help = "the surface: a shrinking sphere, the Eq. 14 morph sphere -> biconcave, or a "
                   "mesh",
           .choices = {"sphere", "morph", "mesh"}},
          {.key = "surface.radius_start_nm",
           .member = &S::radius_start_nm,
           .unit = "nm",
           .help = "with shape = sphere: the radius at the start",
           .lo = 0,
           .lo_open = true,
           .applies = sphere},
          {.key = "surface.radius_end_nm",
           .member = &S::radius_end_nm,
           .unit = "nm",
           .help = "with shape = sphere: the radius after transform_steps",
           .lo = 0,
           .lo_open = true,
           .applies = sphere},
          {.key = "surface.morph_start",
           .member = &S::morph_start,
           .help = "with shape = morph: the Eq. 14 schedule's position at the start (0: sphere)",
           .lo = 0,
           .hi = 1,
           .applies = morph},
          {.key = "surface.morph_end",
           .member = &S::morph_end,
           .help = "with shape = morph: the position after transform_steps (1: biconcave)",
           .lo = 0,
           .hi = 1,
           .applies = morph},
          {.key = "surface.mesh",
           .member = &S::surface_mesh,
           .help = "with shape = mesh: the surface's file (none: start.mesh)",
           .is_file = true,
           .applies = on_mesh},
          {.key = "schedule.transform_steps",
           .member = &S::transform_steps,
           .help = "steps over which the surface changes linearly",
           .lo = 0},
          {.key = "schedule.kT_start",
           .member = &S::kT_start,
           .unit = "epsilon",
           .help = "temperature of the first heating stage",
           .lo = 0,
           .lo_open = true},
          {.key = "schedule.kT_step",
           .member = &S::kT_step,
           .unit = "epsilon",
           .help = "temperature rise per stage",
           .lo = 0},
          {.key = "schedule.kT_max",
           .member = &S::kT_max,
           .unit = "epsilon",
           .help = "the highest temperature tried (>= kT_start); a liquid not melted there is "
                   "an error",
           .lo = 0,
           .lo_open = true},
          {.key = "schedule.stage_steps",
           .member = &S::stage_steps,
           .help = "steps per heating stage",
           .lo = 8},
          {.key = "schedule.melt_slope",
           .member = &S::melt_slope,
           .help = "melted: log-log slope of the mean-squared displacement over a stage's "
                   "second half at least this"},
          {.key = "schedule.melt_msd_a0sq",
           .member = &S::melt_msd_a0sq,
           .unit = "a0^2",
           .help = "melted: and the mean-squared displacement at least this"},
          {.key = "schedule.detect_melting",
           .member = &S::detect_melting,
           .help = "heat until melted (false: the liquid runs at kT_start throughout)"},
          {.key = "schedule.hold_factor",
           .member = &S::hold_factor,
           .help = "the liquid is held at this times the melting temperature",
           .lo = 0,
           .lo_open = true},
          {.key = "schedule.equilibrate_steps",
           .member = &S::equilibrate_steps,
           .help = "steps held there (at least; and until the surface is final) before the "
                   "quench",
           .lo = 0},
          {.key = "schedule.dt_tau",
           .member = &S::dt_tau,
           .unit = "tau",
           .help = "Langevin time step",
           .lo = 0,
           .lo_open = true,
           .hi = 0.1,
           .hi_open = true},
          {.key = "schedule.friction_per_tau",
           .member = &S::friction_per_tau,
           .unit = "1/tau",
           .help = "Langevin friction",
           .lo = 0,
           .lo_open = true},
          {.key = "schedule.flip_every",
           .member = &S::flip_every,
           .help = "steps between Delaunay edge-flip passes",
           .lo = 1},
          {.key = "schedule.quench_tolerance",
           .member = &S::quench_tolerance,
           .unit = "epsilon/sigma",
           .help = "the quench (FIRE) ends when the largest force is below this",
           .lo = 0,
           .lo_open = true},
          {.key = "schedule.quench_max_steps",
           .member = &S::quench_max_steps,
           .help = "the quench's step limit",
           .lo = 0},
          {.key = "schedule.quench_energy_tolerance",
           .member = &S::quench_energy_tolerance,
           .help = "or when the energy changes by less than this, relative, over 1,000 steps",
           .lo = 0},
          {.key = "statistics.r_c_nm",
           .member = &S::r_c_nm,
           .unit = "nm",
           .help = "R_C: links join vertices closer than this (0: 103/75 of the lattice constant)",
           .lo = 0},
          {.key = "statistics.paper_degree_percent",
           .member = &S::paper_degree_percent,
           .unit = "%",
           .help = "the paper's share of vertices by degree (index = degree), to compare with",
           .lo = 0,
           .hi = 100,
           .applies = [](const S& s) { return !s.paper_degree_percent.empty(); }},
          {.key = "statistics.plot",
           .flag = "--no-plot",
           .member = &S::plot,
           .help = "draw DIR/render.png and rdf.png (the flag: no render)",
           .fingerprint = false},
      };)
  return table;
}

void GenerateSettings::reliquefy(const std::string& mesh) {
  start = shape = "mesh";
  start_mesh = surface_mesh = mesh;
}

mesh::Eq14Surface GenerateSettings::final_surface() const {
  if (shape == "sphere") return mesh::Eq14Surface{radius_end_nm, 1, 0, 0};
  return mesh::Eq14Surface::morph(morph_end);
}

GenerateStudy GenerateStudy::from_scene(const Scene& scene, const std::string& mesh) {
  scene.expect_study("generate");
  GenerateStudy g;
  g.scene = scene.path();
  read_settings(generate_settings(), scene, "", g.settings);
  if (!mesh.empty()) g.settings.reliquefy(mesh);
  g.units = MeshUnits::from_scene(scene, "start", {});
  if (!g.settings.reads_mesh() && (g.units.unit || g.units.scale_to_area_um2))
    throw Error(scene.where(g.units.unit ? "start.mesh_units" : "start.scale_to_area_um2") +
                ": a mesh unit applies to mesh files, and this scene reads none");
  return g;
}

namespace {

namespace fs = std::filesystem;

std::string where(const GenerateStudy& g) {
  return g.scene.empty() ? std::string("generate") : g.scene;
}

// The study with the defaults that follow other keys filled in (name, surface.mesh, sigma_nm,
// the liquid's full name) and the rules between keys checked. Every entry point resolves once;
// the functions below take resolved studies.
GenerateStudy resolved(const GenerateStudy& study) {
  GenerateStudy g = study;
  GenerateSettings& s = g.settings;
  const std::string at = where(g) + ": ";
  check_settings(generate_settings(), s, at);
  if (s.name.empty()) s.name = g.scene.empty() ? "network" : fs::path(g.scene).stem().string();
  if (s.start == "network" && s.start_network.empty())
    throw Error(at + "start.from = \"network\" needs start.network (a generate scene file)");
  if (s.start == "mesh" && s.start_mesh.empty())
    throw Error(at + "start.from = \"mesh\" needs start.mesh (an .off or .ply file)");
  s.potential = mesh::to_string(mesh::liquid_kind_from_string(s.potential));
  if (s.sigma_nm > 0 && s.lattice_constant_nm == 0)
    throw Error(
        at + "liquid.sigma_nm and lattice_constant_nm = 0 (from the density) exclude each other");
  if (s.sigma_nm == 0)
    s.sigma_nm = mesh::LiquidPotential::lennard_jones(
                     s.lattice_constant_nm > 0 ? s.lattice_constant_nm : 75, s.lj_cutoff_sigma)
                     .sigma_nm;
  if (s.surface_mesh.empty()) s.surface_mesh = s.start_mesh;
  if (s.shape == "mesh" && s.surface_mesh.empty())
    throw Error(at + "surface.shape = \"mesh\" needs surface.mesh (or start.mesh)");
  if (!(s.kT_max >= s.kT_start)) throw Error(at + "schedule.kT_max must be >= kT_start");
  return g;
}

// The resolved settings as JSON; `fingerprint_only`: those that determine the network (the
// cache key).
nlohmann::json study_json(const GenerateStudy& g, bool fingerprint_only) {
  nlohmann::json j = settings_json(generate_settings(), g.settings, fingerprint_only);
  j["study"] = "generate";
  // Only with a mesh: the other scenes' cache keys stay as they were.
  if (g.settings.reads_mesh()) j["start"].update(g.units.to_json());
  return j;
}

mesh::LiquidPotential potential_of(const GenerateSettings& s) {
  mesh::LiquidPotential p;
  p.kind = mesh::liquid_kind_from_string(s.potential);
  p.sigma_nm = s.sigma_nm;
  p.lj_cutoff = s.lj_cutoff_sigma;
  p.sw_lambda = s.sw_lambda;
  p.sw_theta0_deg = s.sw_theta0_deg;
  return p;
}

// The heating, equilibration and quench (the surface and flip criterion are set by generate).
mesh::LiquefySchedule schedule_of(const GenerateSettings& s) {
  mesh::LiquefySchedule q;
  q.transform_steps = s.transform_steps;
  q.kT_start = s.kT_start, q.kT_step = s.kT_step, q.kT_max = s.kT_max;
  q.stage_steps = s.stage_steps;
  q.melt_slope = s.melt_slope, q.melt_msd_a0sq = s.melt_msd_a0sq;
  q.detect_melting = s.detect_melting;
  q.hold_factor = s.hold_factor;
  q.equilibrate_steps = s.equilibrate_steps;
  q.lattice_constant_nm = s.lattice_constant_nm;
  q.dynamics.dt = s.dt_tau, q.dynamics.friction = s.friction_per_tau;
  q.flip_every = s.flip_every;
  q.quench.force_tolerance = s.quench_tolerance;
  q.quench.max_steps = s.quench_max_steps;
  q.quench.energy_tolerance = s.quench_energy_tolerance;
  return q;
}

// Percent of vertices by degree as {"degree": percent}, the classes present only.
nlohmann::json histogram_json(const std::vector<int>& degree) {
  const std::vector<double> h = mesh::degree_histogram(degree);
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t d = 0; d < h.size(); ++d)
    if (h[d] > 0) j[std::to_string(d)] = h[d];
  return j;
}

double mean_of(const std::vector<int>& v) {
  double s = 0;
  for (int x : v) s += x;
  return v.empty() ? 0 : s / v.size();
}

// The start particles and their triangulation.
mesh::Surface start_surface(const GenerateStudy& g, bool progress) {
  const GenerateSettings& s = g.settings;
  mesh::Surface start;
  if (s.start == "icosahedron") {
    const double r =
        s.shape == "sphere" ? s.radius_start_nm : mesh::Eq14Surface::morph(s.morph_start).R;
    start = mesh::icosphere(s.icosahedron_level, r);
  } else if (s.start == "network") {
    start = cached_network(GenerateStudy::from_scene(Scene::read(s.start_network)), progress);
  } else {
    start = read_scaled(s.start_mesh, g.units);
    check_cell_area(s.start_mesh, start.topology, start.x, g.units, "a network to liquefy");
  }
  if (s.delete_count > 0) {
    if (s.delete_count > start.topology.num_vertices() - 4)
      throw Error(where(g) + ": start.delete = " + std::to_string(s.delete_count) +
                  " leaves fewer than 4 of the " + std::to_string(start.topology.num_vertices()) +
                  " vertices");
    start = mesh::decimate(start, s.delete_count, s.seed);
  }
  return start;
}

mesh::SurfaceSchedule surface_schedule(const GenerateStudy& g) {
  const GenerateSettings& s = g.settings;
  if (s.shape == "sphere") {
    const double r0 = s.radius_start_nm, r1 = s.radius_end_nm;
    return [r0, r1](double t) {
      return std::make_shared<const mesh::Eq14ParticleSurface>(
          mesh::Eq14Surface{r0 + t * (r1 - r0), 1, 0, 0});
    };
  }
  if (s.shape == "morph") {
    const double m0 = s.morph_start, m1 = s.morph_end;
    return [m0, m1](double t) {
      return std::make_shared<const mesh::Eq14ParticleSurface>(
          mesh::Eq14Surface::morph(m0 + t * (m1 - m0)));
    };
  }
  mesh::Surface surface = read_scaled(s.surface_mesh, g.units);
  check_cell_area(s.surface_mesh, surface.topology, surface.x, g.units, "a surface to liquefy on");
  auto shape = std::make_shared<const mesh::TriangleMeshParticleSurface>(std::move(surface));
  return [shape](double) { return shape; };
}

uint64_t fnv1a(const std::string& text) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}

fs::path cache_dir() {
  if (const char* d = std::getenv("ERYTHRO_CACHE_DIR"); d && *d) return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d && *d) return fs::path(d) / "erythro";
  if (const char* d = std::getenv("HOME"); d && *d) return fs::path(d) / ".cache" / "erythro";
  return fs::temp_directory_path() / "erythro-cache";
}

void print_stage(const mesh::LiquefyStage& st) {
  if (st.phase == "quench") {
    std::fprintf(stderr,
                 "  quench      step %8ld  E/N %8.4f  largest force %.3g epsilon/sigma  %6.1f s\n",
                 st.step, st.energy_per_particle, st.max_force, st.wall_s);
    return;
  }
  std::fprintf(stderr,
               "  %-11s step %8ld  kT %6.3f  T %6.3f  E/N %8.4f  msd %7.3f a0^2 (slope %5.2f)  "
               "degree-6 %5.1f%%  flips %8ld  %6.1f s\n",
               st.phase.c_str(), st.step, st.kT, st.temperature, st.energy_per_particle,
               st.msd_a0sq, st.msd_slope, st.degree6_percent, st.flips, st.wall_s);
}

struct Generated {
  mesh::LiquefyResult result;
  mesh::Surface start;
  double lattice_constant_nm = 0;
};

Generated generate(const GenerateStudy& study, bool progress) {
  mesh::Surface start = start_surface(study, progress);
  GenerateStudy at_density = study;
  GenerateSettings& s = at_density.settings;
  if (s.lattice_constant_nm <= 0) {
    // The triangular lattice of the start's density: area per particle sqrt(3)/2 a0^2.
    const double area = mesh::total_area(start.topology, start.x);
    s.lattice_constant_nm = std::sqrt(2 * area / (std::sqrt(3.0) * start.topology.num_vertices()));
    s.sigma_nm =
        mesh::LiquidPotential::lennard_jones(s.lattice_constant_nm, s.lj_cutoff_sigma).sigma_nm;
  }
  const mesh::LiquidPotential potential = potential_of(s);
  mesh::LiquefySchedule sched = schedule_of(s);
  sched.surface = surface_schedule(at_density);
  if (progress)
    std::fprintf(stderr, "generate %s: %d particles, %s liquid, sigma %.4g nm, on %s\n",
                 s.name.c_str(), start.topology.num_vertices(), s.potential.c_str(),
                 potential.sigma_nm, sched.surface(0)->describe().c_str());
  // On the sphere the two Delaunay criteria agree and the radial one matches CGAL exactly;
  // elsewhere the surface's own angles make the better network for Eq. 1.
  sched.criterion =
      s.shape == "sphere" ? mesh::FlipCriterion::projected_sphere : mesh::FlipCriterion::angles;
  Generated g;
  // Each stage is a point to stop at on SIGINT (the Python module's Ctrl-C): a melt of the paper's
  // network takes minutes.
  g.result = mesh::liquefy(start, potential, sched, s.seed, [&](const mesh::LiquefyStage& st) {
    if (progress) print_stage(st);
    if (interrupted()) throw Interrupted();
  });
  g.start = std::move(start);
  g.lattice_constant_nm = s.lattice_constant_nm;
  return g;
}

fs::path cache_file(const GenerateStudy& g) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx",
                static_cast<unsigned long long>(fnv1a(study_json(g, true).dump())));
  return cache_dir() / "networks" / (g.settings.name + "-" + hex + ".ply");
}

// Best effort: a cache that cannot be written costs a rerun, nothing else.
void store_in_cache(const GenerateStudy& g, const mesh::Surface& network, bool progress) {
  const GenerateSettings& s = g.settings;
  const fs::path file = cache_file(g);
  std::error_code ec;
  fs::create_directories(file.parent_path(), ec);
  if (ec) return;
  try {
    mesh::write_ply(file.string(), network);
    if (progress) std::fprintf(stderr, "generate %s: cached as %s\n", s.name.c_str(), file.c_str());
  } catch (const Error&) {
  }
}

// Mean and standard deviation of the triangulation's link lengths (nm).
std::pair<double, double> link_lengths(const mesh::Surface& net) {
  double link_sum = 0, link_sq = 0;
  for (const mesh::Link& l : net.topology.links()) {
    const double len = (net.x.col(l[0]) - net.x.col(l[1])).norm();
    link_sum += len, link_sq += len * len;
  }
  const double mean = link_sum / net.topology.num_links();
  return {mean, std::sqrt(std::max(0.0, link_sq / net.topology.num_links() - mean * mean))};
}

// stats.json's numbers of the network: degrees by the R_C rule (`links`, `degree`) on the
// quenched network and on the thermal snapshot before it, the triangulation, sizes, the run.
nlohmann::json network_stats(const GenerateSettings& s, const Generated& g,
                             const std::vector<mesh::Link>& links, const std::vector<int>& degree,
                             double r_c) {
  const mesh::LiquefyResult& r = g.result;
  const mesh::Surface& net = r.network;
  const int n = net.topology.num_vertices();
  const std::vector<int> thermal_degree = mesh::link_degrees(n, mesh::links_within(r.thermal, r_c));
  const auto [link_mean, link_rms] = link_lengths(net);
  // Shear stored in the triangles (studies/network.hpp) with the paper's shear modulus at this
  // spacing (tweezers parameters coarse-grained to a0): the start against the liquefied result.
  const double mu =
      core::homogenized_moduli(core::Parameters{}.coarse_grained(g.lattice_constant_nm))
          .mu_uN_per_m.closed_form /
      1000.0;
  return {{"network", s.name},
          {"liquid", s.potential},
          {"surface", s.shape == "sphere"  ? "sphere"
                      : s.shape == "morph" ? (s.morph_end == 1 ? "biconcave" : "morph")
                                           : "mesh"},
          {"vertices", n},
          {"r_c_nm", r_c},
          {"degree_histogram", histogram_json(degree)},
          {"mean_degree", mean_of(degree)},
          {"links_rc", links.size()},
          {"triangulation_degree_histogram", histogram_json(net.topology.degree())},
          {"thermal_degree_histogram", histogram_json(thermal_degree)},
          {"thermal_mean_degree", mean_of(thermal_degree)},
          {"triangulation_links", net.topology.num_links()},
          {"link_length_mean_nm", link_mean},
          {"link_length_rms_nm", link_rms},
          {"area_um2", mesh::total_area(net.topology, net.x) * 1e-6},
          {"volume_um3", mesh::enclosed_volume(net.topology, net.x) * 1e-9},
          {"kT_melt", r.kT_melt},
          {"kT_hold", r.kT_hold},
          {"steps", r.steps},
          {"flips", r.flips},
          {"retriangulations", r.retriangulations},
          {"quench",
           {{"steps", r.quench.steps},
            {"max_force_epsilon_per_sigma", r.quench.max_force},
            {"stopped_on", r.quench.by_energy ? "energy" : "force"},
            {"energy_per_particle", r.quench.energy / n}}},
          {"wall_s", r.wall_s},
          {"lattice_constant_nm", g.lattice_constant_nm},
          {"triangle_shear",
           {{"mu_uN_per_m", mu * 1000},
            {"start_pN_nm", triangle_shear_energy(g.start.topology, g.start.x, mu)},
            {"network_pN_nm", triangle_shear_energy(net.topology, net.x, mu)}}}};
}

// The degree histogram against the paper's: model minus paper, in percentage points, for every
// class either has.
nlohmann::json paper_comparison(const std::vector<int>& degree, const GenerateSettings& s) {
  const std::vector<double> h = mesh::degree_histogram(degree);
  const std::vector<double>& published = s.paper_degree_percent;
  nlohmann::json diff = nlohmann::json::object(), paper = nlohmann::json::object();
  double worst = 0;
  for (std::size_t d = 0; d < std::max(h.size(), published.size()); ++d) {
    const double model = d < h.size() ? h[d] : 0;
    const double pub = d < published.size() ? published[d] : 0;
    if (model == 0 && pub == 0) continue;
    if (pub > 0) paper[std::to_string(d)] = pub;
    diff[std::to_string(d)] = model - pub;
    worst = std::max(worst, std::abs(model - pub));
  }
  return {{"paper_degree_histogram", paper}, {"difference_pp", diff}, {"max_difference_pp", worst}};
}

// The analytic final surface's area and volume, and the vertex farthest from it.
nlohmann::json analytic_json(const mesh::Eq14Surface& shape, const mesh::Points& x) {
  double worst = 0;
  for (Eigen::Index i = 0; i < x.cols(); ++i) worst = std::max(worst, shape.distance(x.col(i)));
  return {{"area_um2", shape.area() * 1e-6},
          {"volume_um3", shape.volume() * 1e-9},
          {"max_vertex_distance_nm", worst}};
}

// g(r) over three lattice spacings as rdf.csv, its first peak and minimum (the paper's recipe
// for R_C) into `stats`; a network too small for it gets a note instead.
std::string rdf_csv(const mesh::Surface& net, double a0, nlohmann::json& stats) {
  try {
    const double rmax = 3.0 * a0;
    const mesh::RadialDistribution rdf =
        mesh::radial_distribution(net.x, mesh::total_area(net.topology, net.x), rmax,
                                  static_cast<int>(std::lround(rmax / (a0 / 20))));
    stats["rdf_first_peak_nm"] = rdf.first_peak_nm;
    stats["rdf_first_minimum_nm"] = rdf.first_minimum_nm;
    std::ostringstream o;
    o << "r_nm,g\n";
    for (std::size_t i = 0; i < rdf.r_nm.size(); ++i) o << rdf.r_nm[i] << "," << rdf.g[i] << "\n";
    return o.str();
  } catch (const Error& e) {
    stats["rdf_note"] = e.what();
    return "";
  }
}

void write_outputs(const fs::path& dir, const Generated& g, const std::vector<mesh::Link>& links,
                   const std::vector<int>& degree, const std::string& rdf,
                   const nlohmann::json& stats) {
  const mesh::Surface& net = g.result.network;
  mesh::write_ply((dir / "network.ply").string(), net);
  mesh::write_off((dir / "network.off").string(), net);
  std::vector<double> deg_rc(degree.begin(), degree.end());
  mesh::write_vtp((dir / "network.vtp").string(), net, {{"degree_rc", 1, deg_rc}});
  mesh::write_links_vtp((dir / "links.vtp").string(), net.x, links);
  mesh::write_vertices_csv((dir / "vertices.csv").string(), net.x,
                           {{"degree", degree}, {"triangulation_degree", net.topology.degree()}});
  if (!rdf.empty())
    write_atomically((dir / "rdf.csv").string(), [&](std::ostream& o) { o << rdf; });
  write_atomically((dir / "log.csv").string(), [&](std::ostream& o) {
    o << "phase,step,kT,temperature,energy_per_particle,msd_a0sq,msd_slope,degree6_percent,flips,"
         "wall_s\n";
    for (const mesh::LiquefyStage& st : g.result.stages)
      o << st.phase << "," << st.step << "," << st.kT << "," << st.temperature << ","
        << st.energy_per_particle << "," << st.msd_a0sq << "," << st.msd_slope << ","
        << st.degree6_percent << "," << st.flips << "," << st.wall_s << "\n";
  });
  write_atomically((dir / "stats.json").string(),
                   [&](std::ostream& o) { o << stats.dump(2) << "\n"; });
}

}  // namespace

nlohmann::json GenerateStudy::to_json() const {
  return study_json(resolved(*this), false);
}

std::string network_cache_file(const GenerateStudy& study) {
  return cache_file(resolved(study)).string();
}

mesh::Surface cached_network(const GenerateStudy& study, bool progress) {
  const GenerateStudy s = resolved(study);
  const fs::path file = cache_file(s);
  if (fs::exists(file)) {
    if (progress)
      std::fprintf(stderr, "generate %s: from the cache, %s\n", s.settings.name.c_str(),
                   file.c_str());
    return mesh::read_surface(file.string());
  }
  Generated g = generate(s, progress);
  store_in_cache(s, g.result.network, progress);
  return std::move(g.result.network);
}

GenerateResult run_generate(const GenerateStudy& study, const std::string& out_dir, bool progress) {
  const GenerateStudy resolved_study = resolved(study);
  const GenerateSettings& s = resolved_study.settings;
  fs::create_directories(out_dir);
  Generated g = generate(resolved_study, progress);
  store_in_cache(resolved_study, g.result.network, progress);
  const mesh::Surface& net = g.result.network;

  // Links by the R_C rule. R_C = 0 scales the paper's 103 nm with the lattice constant (for
  // networks of other spacings).
  const double r_c = s.r_c_nm > 0 ? s.r_c_nm : 103.0 / 75.0 * g.lattice_constant_nm;
  const std::vector<mesh::Link> links = mesh::links_within(net.x, r_c);
  const std::vector<int> degree = mesh::link_degrees(net.topology.num_vertices(), links);
  nlohmann::json stats = network_stats(s, g, links, degree, r_c);
  stats["settings"] = study_json(resolved_study, false);
  if (!s.paper_degree_percent.empty()) stats.update(paper_comparison(degree, s));
  if (s.analytic()) stats["analytic"] = analytic_json(s.final_surface(), net.x);
  const std::string rdf = rdf_csv(net, g.lattice_constant_nm, stats);
  write_outputs(fs::path(out_dir), g, links, degree, rdf, stats);
  return {stats, std::move(g.result.network)};
}

}  // namespace erythro::studies
