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
#include "studies/network.hpp"

namespace erythro::studies {
namespace {

namespace fs = std::filesystem;

std::string where(const GenerateSettings& s) {
  return s.scene_path.empty() ? std::string("generate") : s.scene_path;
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
mesh::Surface start_surface(const GenerateSettings& s, bool progress) {
  mesh::Surface start;
  if (s.start == "icosahedron") {
    const double r =
        s.shape == "sphere" ? s.radius_start_nm : mesh::Eq14Surface::morph(s.morph_start).R;
    start = mesh::icosphere(s.icosahedron_level, r);
  } else if (s.start == "network") {
    const GenerateSettings parent = GenerateSettings::from_scene(Scene::read(s.start_network));
    start = cached_network(parent, progress);
  } else {
    start = read_scaled(s.start_mesh, s.mesh_units);
    check_cell_area(s.start_mesh, start.topology, start.x, s.mesh_units, "a network to liquefy");
  }
  if (s.delete_count > 0) {
    if (s.delete_count > start.topology.num_vertices() - 4)
      throw Error(where(s) + ": start.delete = " + std::to_string(s.delete_count) +
                  " leaves fewer than 4 of the " + std::to_string(start.topology.num_vertices()) +
                  " vertices");
    start = mesh::decimate(start, s.delete_count, s.seed);
  }
  return start;
}

mesh::SurfaceSchedule surface_schedule(const GenerateSettings& s) {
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
  mesh::Surface surface = read_scaled(s.surface_mesh, s.mesh_units);
  check_cell_area(s.surface_mesh, surface.topology, surface.x, s.mesh_units,
                  "a surface to liquefy on");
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

}  // namespace

GenerateSettings GenerateSettings::from_scene(const Scene& scene, const std::string& mesh) {
  scene.expect_study("generate");
  GenerateSettings s;
  s.scene_path = scene.path();
  const std::string at = where(s) + ": ";
  s.name = scene.string("name").value_or(fs::path(scene.path()).stem().string());
  s.start = scene.string("start.from").value_or("icosahedron");
  s.icosahedron_level = static_cast<int>(scene.integer("start.icosahedron_level").value_or(6));
  s.start_network = scene.file("start.network").value_or("");
  s.start_mesh = scene.file("start.mesh").value_or("");
  s.delete_count = static_cast<int>(scene.integer("start.delete").value_or(0));
  s.seed = static_cast<uint64_t>(scene.integer("start.seed").value_or(1));
  if (!mesh.empty()) {
    s.start = "mesh";
    s.start_mesh = mesh;
  }
  if (s.start != "icosahedron" && s.start != "network" && s.start != "mesh")
    throw Error(at + "start.from must be icosahedron, network or mesh, not '" + s.start + "'");
  if (s.start == "network" && s.start_network.empty())
    throw Error(at + "start.from = \"network\" needs start.network (a generate scene file)");
  if (s.start == "mesh" && s.start_mesh.empty())
    throw Error(at + "start.from = \"mesh\" needs start.mesh (an .off or .ply file)");
  if (s.icosahedron_level < 1 || s.icosahedron_level > 8)
    throw Error(at + "start.icosahedron_level must be in 1..8");
  if (s.delete_count < 0) throw Error(at + "start.delete must be >= 0");

  const std::string kind = scene.string("liquid.potential").value_or("lennard_jones");
  try {
    s.potential.kind = mesh::liquid_kind_from_string(kind);
  } catch (const Error& e) {
    throw Error(at + "liquid.potential: " + e.what());
  }
  s.lattice_constant_nm = scene.number("liquid.lattice_constant_nm").value_or(75);
  const double cutoff = scene.number("liquid.lj_cutoff_sigma").value_or(2.5);
  // sigma: the LJ choice (a0 = lattice_constant) for both liquids unless given (the paper takes
  // the Stillinger-Weber sigma "identical to that of the Lennard-Jones potential").
  if (!(s.lattice_constant_nm >= 0))
    throw Error(at + "liquid.lattice_constant_nm must be >= 0 (0: from the density)");
  const mesh::LiquidPotential lj = mesh::LiquidPotential::lennard_jones(
      s.lattice_constant_nm > 0 ? s.lattice_constant_nm : 75, cutoff);
  s.potential.lj_cutoff = cutoff;
  const std::optional<double> sigma = scene.number("liquid.sigma_nm");
  if (sigma && s.lattice_constant_nm == 0)
    throw Error(
        at + "liquid.sigma_nm and lattice_constant_nm = 0 (from the density) exclude each other");
  s.potential.sigma_nm = sigma.value_or(lj.sigma_nm);
  s.potential.sw_lambda = scene.number("liquid.sw_lambda").value_or(s.potential.sw_lambda);
  s.potential.sw_theta0_deg =
      scene.number("liquid.sw_theta0_deg").value_or(s.potential.sw_theta0_deg);
  if (!(s.potential.sigma_nm > 0)) throw Error(at + "liquid.sigma_nm must be positive");
  if (!(s.potential.sw_lambda >= 0)) throw Error(at + "liquid.sw_lambda must be >= 0");

  s.shape = scene.string("surface.shape").value_or("sphere");
  if (!mesh.empty()) s.shape = "mesh";
  s.radius_start_nm = scene.number("surface.radius_start_nm").value_or(3980);
  s.radius_end_nm = scene.number("surface.radius_end_nm").value_or(3270);
  s.morph_start = scene.number("surface.morph_start").value_or(0);
  s.morph_end = scene.number("surface.morph_end").value_or(1);
  s.surface_mesh = scene.file("surface.mesh").value_or(s.start_mesh);
  if (!mesh.empty()) s.surface_mesh = mesh;
  if (s.shape != "sphere" && s.shape != "morph" && s.shape != "mesh")
    throw Error(at + "surface.shape must be sphere, morph or mesh, not '" + s.shape + "'");
  if (s.shape == "sphere" && !(s.radius_start_nm > 0 && s.radius_end_nm > 0))
    throw Error(at + "surface.radius_start_nm and radius_end_nm must be positive");
  if (s.shape == "morph" &&
      !(s.morph_start >= 0 && s.morph_start <= 1 && s.morph_end >= 0 && s.morph_end <= 1))
    throw Error(at + "surface.morph_start and morph_end must be in [0, 1]");
  if (s.shape == "mesh" && s.surface_mesh.empty())
    throw Error(at + "surface.shape = \"mesh\" needs surface.mesh (or start.mesh)");
  s.mesh_units = MeshUnits::from_scene(scene, "start", {});
  if (!s.reads_mesh() && (s.mesh_units.unit || s.mesh_units.scale_to_area_um2))
    throw Error(scene.where(s.mesh_units.unit ? "start.mesh_units" : "start.scale_to_area_um2") +
                ": a mesh unit applies to mesh files, and this scene reads none");

  mesh::LiquefySchedule& q = s.schedule;
  q.transform_steps = scene.integer("schedule.transform_steps").value_or(q.transform_steps);
  q.kT_start = scene.number("schedule.kT_start").value_or(q.kT_start);
  q.kT_step = scene.number("schedule.kT_step").value_or(q.kT_step);
  q.kT_max = scene.number("schedule.kT_max").value_or(q.kT_max);
  q.stage_steps = scene.integer("schedule.stage_steps").value_or(q.stage_steps);
  q.melt_slope = scene.number("schedule.melt_slope").value_or(q.melt_slope);
  q.melt_msd_a0sq = scene.number("schedule.melt_msd_a0sq").value_or(q.melt_msd_a0sq);
  q.detect_melting = scene.boolean("schedule.detect_melting").value_or(q.detect_melting);
  q.hold_factor = scene.number("schedule.hold_factor").value_or(q.hold_factor);
  q.equilibrate_steps = scene.integer("schedule.equilibrate_steps").value_or(q.equilibrate_steps);
  q.dynamics.dt = scene.number("schedule.dt_tau").value_or(q.dynamics.dt);
  q.dynamics.friction = scene.number("schedule.friction_per_tau").value_or(q.dynamics.friction);
  q.flip_every = static_cast<int>(scene.integer("schedule.flip_every").value_or(q.flip_every));
  q.quench.force_tolerance =
      scene.number("schedule.quench_tolerance").value_or(q.quench.force_tolerance);
  q.quench.max_steps = scene.integer("schedule.quench_max_steps").value_or(q.quench.max_steps);
  q.quench.energy_tolerance =
      scene.number("schedule.quench_energy_tolerance").value_or(q.quench.energy_tolerance);
  if (!(q.quench.energy_tolerance >= 0))
    throw Error(at + "schedule.quench_energy_tolerance must be >= 0");
  q.lattice_constant_nm = s.lattice_constant_nm;
  if (q.transform_steps < 0) throw Error(at + "schedule.transform_steps must be >= 0");
  if (q.stage_steps < 8) throw Error(at + "schedule.stage_steps must be at least 8");
  if (q.equilibrate_steps < 0) throw Error(at + "schedule.equilibrate_steps must be >= 0");
  if (!(q.kT_start > 0)) throw Error(at + "schedule.kT_start must be positive");
  if (!(q.kT_step >= 0)) throw Error(at + "schedule.kT_step must be >= 0");
  if (!(q.kT_max >= q.kT_start)) throw Error(at + "schedule.kT_max must be >= kT_start");
  if (!(q.hold_factor > 0)) throw Error(at + "schedule.hold_factor must be positive");
  if (!(q.dynamics.dt > 0 && q.dynamics.dt < 0.1))
    throw Error(at + "schedule.dt_tau must be in (0, 0.1)");
  if (!(q.dynamics.friction > 0)) throw Error(at + "schedule.friction_per_tau must be positive");
  if (q.flip_every < 1) throw Error(at + "schedule.flip_every must be at least 1");
  if (!(q.quench.force_tolerance > 0))
    throw Error(at + "schedule.quench_tolerance must be positive");

  s.r_c_nm = scene.number("statistics.r_c_nm").value_or(103);
  if (!(s.r_c_nm >= 0)) throw Error(at + "statistics.r_c_nm must be >= 0 (0: 103/75 of a0)");
  s.paper_degree_percent =
      scene.numbers("statistics.paper_degree_percent").value_or(std::vector<double>{});
  return s;
}

mesh::Eq14Surface GenerateSettings::final_surface() const {
  if (shape == "sphere") return mesh::Eq14Surface{radius_end_nm, 1, 0, 0};
  return mesh::Eq14Surface::morph(morph_end);
}

nlohmann::json GenerateSettings::to_json() const {
  nlohmann::json start_j = {{"from", start}, {"delete", delete_count}, {"seed", seed}};
  if (start == "icosahedron") start_j["icosahedron_level"] = icosahedron_level;
  if (start == "network") start_j["network"] = start_network;
  if (start == "mesh") start_j["mesh"] = start_mesh;
  // Only with a mesh: the other scenes' cache keys stay as they were.
  if (reads_mesh()) start_j.update(mesh_units.to_json());
  nlohmann::json liquid = {{"potential", mesh::to_string(potential.kind)},
                           {"sigma_nm", potential.sigma_nm},
                           {"lattice_constant_nm", lattice_constant_nm}};
  if (potential.kind == mesh::LiquidKind::lennard_jones)
    liquid["lj_cutoff_sigma"] = potential.lj_cutoff;
  else
    liquid.update({{"sw_lambda", potential.sw_lambda}, {"sw_theta0_deg", potential.sw_theta0_deg}});
  nlohmann::json surface = {{"shape", shape}};
  if (shape == "sphere")
    surface.update({{"radius_start_nm", radius_start_nm}, {"radius_end_nm", radius_end_nm}});
  if (shape == "morph") surface.update({{"morph_start", morph_start}, {"morph_end", morph_end}});
  if (shape == "mesh") surface["mesh"] = surface_mesh;
  const mesh::LiquefySchedule& q = schedule;
  const nlohmann::json sched = {{"transform_steps", q.transform_steps},
                                {"kT_start", q.kT_start},
                                {"kT_step", q.kT_step},
                                {"kT_max", q.kT_max},
                                {"stage_steps", q.stage_steps},
                                {"melt_slope", q.melt_slope},
                                {"melt_msd_a0sq", q.melt_msd_a0sq},
                                {"detect_melting", q.detect_melting},
                                {"hold_factor", q.hold_factor},
                                {"equilibrate_steps", q.equilibrate_steps},
                                {"dt_tau", q.dynamics.dt},
                                {"friction_per_tau", q.dynamics.friction},
                                {"flip_every", q.flip_every},
                                {"quench_tolerance", q.quench.force_tolerance},
                                {"quench_max_steps", q.quench.max_steps},
                                {"quench_energy_tolerance", q.quench.energy_tolerance}};
  nlohmann::json statistics = {{"r_c_nm", r_c_nm}};
  if (!paper_degree_percent.empty()) statistics["paper_degree_percent"] = paper_degree_percent;
  return {{"study", "generate"}, {"name", name},      {"start", start_j},        {"liquid", liquid},
          {"surface", surface},  {"schedule", sched}, {"statistics", statistics}};
}

namespace {

struct Generated {
  mesh::LiquefyResult result;
  mesh::Surface start;
  double lattice_constant_nm = 0;
};

Generated generate(const GenerateSettings& settings, bool progress) {
  mesh::Surface start = start_surface(settings, progress);
  GenerateSettings s = settings;
  if (s.lattice_constant_nm <= 0) {
    // The triangular lattice of the start's density: area per particle sqrt(3)/2 a0^2.
    const double area = mesh::total_area(start.topology, start.x);
    s.lattice_constant_nm = std::sqrt(2 * area / (std::sqrt(3.0) * start.topology.num_vertices()));
    s.potential.sigma_nm =
        mesh::LiquidPotential::lennard_jones(s.lattice_constant_nm, s.potential.lj_cutoff).sigma_nm;
    s.schedule.lattice_constant_nm = s.lattice_constant_nm;
  }
  mesh::LiquefySchedule sched = s.schedule;
  sched.surface = surface_schedule(s);
  if (progress)
    std::fprintf(stderr, "generate %s: %d particles, %s liquid, sigma %.4g nm, on %s\n",
                 s.name.c_str(), start.topology.num_vertices(),
                 mesh::to_string(s.potential.kind).c_str(), s.potential.sigma_nm,
                 sched.surface(0)->describe().c_str());
  // On the sphere the two Delaunay criteria agree and the radial one matches CGAL exactly;
  // elsewhere the surface's own angles make the better network for Eq. 1.
  sched.criterion =
      s.shape == "sphere" ? mesh::FlipCriterion::projected_sphere : mesh::FlipCriterion::angles;
  Generated g;
  g.result = mesh::liquefy(start, s.potential, sched, s.seed,
                           progress ? mesh::LiquefyProgress(print_stage) : mesh::LiquefyProgress());
  g.start = std::move(start);
  g.lattice_constant_nm = s.lattice_constant_nm;
  return g;
}

// The cache entry of a scene's network: named after the scene, keyed by a hash of every resolved
// setting (a changed setting is a different network).
fs::path cache_file(const GenerateSettings& s) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx",
                static_cast<unsigned long long>(fnv1a(s.to_json().dump())));
  return cache_dir() / "networks" / (s.name + "-" + hex + ".ply");
}

// Best effort: a cache that cannot be written costs a rerun, nothing else.
void store_in_cache(const GenerateSettings& s, const mesh::Surface& network, bool progress) {
  const fs::path file = cache_file(s);
  std::error_code ec;
  fs::create_directories(file.parent_path(), ec);
  if (ec) return;
  try {
    mesh::write_ply(file.string(), network);
    if (progress) std::fprintf(stderr, "generate %s: cached as %s\n", s.name.c_str(), file.c_str());
  } catch (const Error&) {
  }
}

}  // namespace

mesh::Surface cached_network(const GenerateSettings& s, bool progress) {
  const fs::path file = cache_file(s);
  if (fs::exists(file)) {
    if (progress)
      std::fprintf(stderr, "generate %s: from the cache, %s\n", s.name.c_str(), file.c_str());
    return mesh::read_surface(file.string());
  }
  Generated g = generate(s, progress);
  store_in_cache(s, g.result.network, progress);
  return std::move(g.result.network);
}

nlohmann::json run_generate(const GenerateSettings& s, const std::string& out_dir, bool progress) {
  fs::create_directories(out_dir);
  const fs::path dir(out_dir);
  Generated g = generate(s, progress);
  store_in_cache(s, g.result.network, progress);
  const mesh::LiquefyResult& r = g.result;
  const mesh::Surface& net = r.network;
  const int n = net.topology.num_vertices();

  // Links by the R_C rule, on the quenched network and on the thermal snapshot before it. R_C = 0
  // scales the paper's 103 nm with the lattice constant (for networks of other spacings).
  const double r_c = s.r_c_nm > 0 ? s.r_c_nm : 103.0 / 75.0 * g.lattice_constant_nm;
  const std::vector<mesh::Link> links = mesh::links_within(net.x, r_c);
  const std::vector<int> degree = mesh::link_degrees(n, links);
  const std::vector<int> thermal_degree = mesh::link_degrees(n, mesh::links_within(r.thermal, r_c));
  const double area = mesh::total_area(net.topology, net.x);
  const double volume = mesh::enclosed_volume(net.topology, net.x);
  double link_sum = 0, link_sq = 0;
  for (const mesh::Link& l : net.topology.links()) {
    const double len = (net.x.col(l[0]) - net.x.col(l[1])).norm();
    link_sum += len, link_sq += len * len;
  }
  const double link_mean = link_sum / net.topology.num_links();
  const double link_rms =
      std::sqrt(std::max(0.0, link_sq / net.topology.num_links() - link_mean * link_mean));

  nlohmann::json stats = {
      {"network", s.name},
      {"liquid", mesh::to_string(s.potential.kind)},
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
      {"area_um2", area * 1e-6},
      {"volume_um3", volume * 1e-9},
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
      {"settings", s.to_json()}};
  // Shear stored in the triangles (studies/network.hpp) with the paper's shear modulus at this
  // spacing (tweezers parameters coarse-grained to a0): the start against the liquefied result.
  const double mu =
      core::homogenized_moduli(core::Parameters{}.coarse_grained(g.lattice_constant_nm))
          .mu_uN_per_m.closed_form /
      1000.0;
  stats["lattice_constant_nm"] = g.lattice_constant_nm;
  stats["triangle_shear"] = {
      {"mu_uN_per_m", mu * 1000},
      {"start_pN_nm", triangle_shear_energy(g.start.topology, g.start.x, mu)},
      {"network_pN_nm", triangle_shear_energy(net.topology, net.x, mu)}};
  if (!s.paper_degree_percent.empty()) {
    // Model minus paper, in percentage points, for every class either has.
    const std::vector<double> h = mesh::degree_histogram(degree);
    nlohmann::json diff = nlohmann::json::object(), paper = nlohmann::json::object();
    double worst = 0;
    for (std::size_t d = 0; d < std::max(h.size(), s.paper_degree_percent.size()); ++d) {
      const double model = d < h.size() ? h[d] : 0;
      const double pub = d < s.paper_degree_percent.size() ? s.paper_degree_percent[d] : 0;
      if (model == 0 && pub == 0) continue;
      if (pub > 0) paper[std::to_string(d)] = pub;
      diff[std::to_string(d)] = model - pub;
      worst = std::max(worst, std::abs(model - pub));
    }
    stats["paper_degree_histogram"] = paper;
    stats["difference_pp"] = diff;
    stats["max_difference_pp"] = worst;
  }
  if (s.analytic()) {
    const mesh::Eq14Surface shape = s.final_surface();
    double worst = 0;
    for (int i = 0; i < n; ++i) worst = std::max(worst, shape.distance(net.x.col(i)));
    stats["analytic"] = {{"area_um2", shape.area() * 1e-6},
                         {"volume_um3", shape.volume() * 1e-9},
                         {"max_vertex_distance_nm", worst}};
  }
  // g(r) and its first minimum (the paper's recipe for R_C), over three lattice spacings.
  std::string rdf_csv;
  try {
    const double rmax = 3.0 * s.lattice_constant_nm;
    const mesh::RadialDistribution rdf = mesh::radial_distribution(
        net.x, area, rmax, static_cast<int>(std::lround(rmax / (s.lattice_constant_nm / 20))));
    stats["rdf_first_peak_nm"] = rdf.first_peak_nm;
    stats["rdf_first_minimum_nm"] = rdf.first_minimum_nm;
    std::ostringstream o;
    o << "r_nm,g\n";
    for (std::size_t i = 0; i < rdf.r_nm.size(); ++i) o << rdf.r_nm[i] << "," << rdf.g[i] << "\n";
    rdf_csv = o.str();
  } catch (const Error& e) {
    stats["rdf_note"] = e.what();
  }

  // Files.
  mesh::write_ply((dir / "network.ply").string(), net);
  mesh::write_off((dir / "network.off").string(), net);
  std::vector<double> deg_rc(degree.begin(), degree.end());
  mesh::write_vtp((dir / "network.vtp").string(), net, {{"degree_rc", 1, deg_rc}});
  mesh::write_links_vtp((dir / "links.vtp").string(), net.x, links);
  mesh::write_vertices_csv((dir / "vertices.csv").string(), net.x,
                           {{"degree", degree}, {"triangulation_degree", net.topology.degree()}});
  if (!rdf_csv.empty())
    write_atomically((dir / "rdf.csv").string(), [&](std::ostream& o) { o << rdf_csv; });
  write_atomically((dir / "log.csv").string(), [&](std::ostream& o) {
    o << "phase,step,kT,temperature,energy_per_particle,msd_a0sq,msd_slope,degree6_percent,flips,"
         "wall_s\n";
    for (const mesh::LiquefyStage& st : r.stages)
      o << st.phase << "," << st.step << "," << st.kT << "," << st.temperature << ","
        << st.energy_per_particle << "," << st.msd_a0sq << "," << st.msd_slope << ","
        << st.degree6_percent << "," << st.flips << "," << st.wall_s << "\n";
  });
  write_atomically((dir / "stats.json").string(),
                   [&](std::ostream& o) { o << stats.dump(2) << "\n"; });
  return stats;
}

}  // namespace erythro::studies
