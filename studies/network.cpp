#include "studies/network.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "base/error.hpp"
#include "mesh/generators.hpp"
#include "mesh/io.hpp"
#include "studies/generate.hpp"

namespace erythro::studies {

mesh::Surface sphere_network(int level, int vertices, uint64_t seed) {
  const mesh::Surface ico = mesh::icosphere(level, mesh::Eq14Surface::sphere().R);
  const int n = ico.topology.num_vertices();
  if (vertices < 12 || vertices > n)
    throw Error("network: " + std::to_string(vertices) + " vertices asked of the level-" +
                std::to_string(level) + " icosahedron network, which has " + std::to_string(n));
  return mesh::reorder_for_locality(mesh::decimate(ico, n - vertices, seed));
}

mesh::Surface paper_network(uint64_t seed) {
  return sphere_network(6, 28673, seed);
}

double triangle_shear_energy(const mesh::Topology& topology, const mesh::Points& x, double mu) {
  double e = 0;
  for (const mesh::Triangle& t : topology.triangles()) {
    const Eigen::Vector3d a = x.col(t[0]), b = x.col(t[1]), c = x.col(t[2]);
    const double sum_l2 = (b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm();
    const double area = 0.5 * (b - a).cross(c - a).norm();
    e += sum_l2 / (2 * std::sqrt(3.0)) - 2 * area;
  }
  return 0.5 * mu * e;
}

double mean_link_length(const mesh::Surface& s) {
  double sum = 0;
  for (const auto& l : s.topology.links()) sum += (s.x.col(l[0]) - s.x.col(l[1])).norm();
  return sum / s.topology.num_links();
}

bool needs_coarse_graining(double mean_link_nm, double L0_nm) {
  return std::abs(mean_link_nm / L0_nm - 1) > kCoarseGrainTolerance;
}

mesh::Surface read_scaled(const std::string& path, const MeshUnits& units, double area) {
  mesh::Surface s = mesh::read_surface(path);
  s.x *= units.factor(area > 0 ? area : mesh::total_area(s.topology, s.x));
  return s;
}

void check_input_scale(const mesh::Topology& topology, const mesh::Points& x,
                       const mesh::Points& reference, const std::string& mesh,
                       const std::string& reference_mesh, const core::Parameters& params,
                       bool coarse_grained, const MeshUnits& units) {
  check_scale(mesh, topology, x, params, coarse_grained, units);
  if (!reference_mesh.empty())
    check_scale(reference_mesh, topology, reference, params, coarse_grained, units);
}

NetworkInput read_network(const std::string& mesh, const std::string& reference_mesh,
                          double tweezers_force, const MeshUnits& units) {
  // The mesh's own area in file units sets the factor of --scale-to-area for both files.
  NetworkInput in{mesh::read_surface(mesh), {}, {}};
  const double area = mesh::total_area(in.surface.topology, in.surface.x);
  in.surface.x *= units.factor(area);
  in.reference = in.surface.x;
  if (!reference_mesh.empty()) {
    const mesh::Surface r = read_scaled(reference_mesh, units, area);
    if (r.topology.triangles() != in.surface.topology.triangles())
      throw Error(reference_mesh + ": the reference mesh must have the same triangles as " + mesh);
    in.reference = r.x;
  }
  if (tweezers_force != 0) in.loads = core::tweezers_loads(in.surface.x, tweezers_force);
  return in;
}

NetworkSpec NetworkSpec::from_scene(const Scene& scene, NetworkSpec d) {
  if (auto v = scene.file("network.mesh")) d.mesh = *v;
  if (auto v = scene.file("network.generate")) d.generate_scene = *v;
  if (!d.mesh.empty() && !d.generate_scene.empty())
    throw Error(scene.where("network.mesh") +
                ": network.mesh and network.generate exclude each other");
  if (auto v = scene.file("network.reference_mesh")) d.reference_mesh = *v;
  if (auto v = scene.integer("network.level")) d.level = static_cast<int>(*v);
  if (auto v = scene.integer("network.vertices")) d.vertices = static_cast<int>(*v);
  if (auto v = scene.integer("network.seed")) d.seed = static_cast<uint64_t>(*v);
  if (auto v = scene.string("network.shape")) d.shape = *v;
  if (auto v = scene.boolean("network.coarse_grain")) d.coarse_grain = *v;
  d.units = MeshUnits::from_scene(scene, "network", d.units);
  if (d.shape != "sphere" && d.shape != "biconcave")
    throw Error(scene.where("network.shape") +
                ": network.shape must be \"sphere\" or \"biconcave\", not \"" + d.shape + "\"");
  if (d.level < 1 || d.level > 8)
    throw Error(scene.where("network.level") + ": network.level must be 1 to 8, not " +
                std::to_string(d.level));
  return d;
}

nlohmann::json NetworkSpec::units_json() const {
  return mesh.empty() ? nlohmann::json::object() : units.to_json();
}

nlohmann::json NetworkSpec::with_units(nlohmann::json j) const {
  j.update(units_json());
  return j;
}

std::string NetworkSpec::describe() const {
  if (!generate_scene.empty()) return "the network of " + generate_scene;
  if (!generated()) return mesh;
  return std::to_string(vertices) + "-vertex network (level " + std::to_string(level) + ", seed " +
         std::to_string(seed) + ") on the " + shape + " surface";
}

StartNetwork make_network(const NetworkSpec& spec, double L0_nm) {
  StartNetwork n;
  if (!spec.generate_scene.empty()) {
    // Stress-free where it was made (the liquefied network's premise): its own reference.
    n.surface = cached_network(GenerateStudy::from_scene(Scene::read(spec.generate_scene)), true);
    n.reference = n.surface.x;
    n.mean_link_nm = mean_link_length(n.surface);
    n.coarse_grain = spec.coarse_grain.value_or(needs_coarse_graining(n.mean_link_nm, L0_nm));
    return n;
  }
  if (!spec.generated()) {
    NetworkInput in = read_network(spec.mesh, spec.reference_mesh, 0.0, spec.units);
    n.surface = std::move(in.surface);
    n.reference = std::move(in.reference);
    n.coarse_grain = spec.coarse_grain.value_or(false);
    if (n.coarse_grain) n.mean_link_nm = mean_link_length(n.surface);
    return n;
  }
  const mesh::Surface sphere = sphere_network(spec.level, spec.vertices, spec.seed);
  n.mean_link_nm = mean_link_length(sphere);
  n.surface = spec.shape == "biconcave"
                  ? mesh::map_equal_area(sphere, mesh::Eq14Surface::biconcave())
                  : sphere;
  n.reference = n.surface.x;
  n.coarse_grain = spec.coarse_grain.value_or(needs_coarse_graining(n.mean_link_nm, L0_nm));
  return n;
}

void check_input_scale(const NetworkSpec& spec, const StartNetwork& start,
                       const core::Parameters& params, const GivenStart* given) {
  if (spec.mesh.empty() && !given) return;  // generated: at the model's scale by construction
  check_input_scale(start.surface.topology, start.surface.x, start.reference,
                    given ? given->name : spec.mesh, spec.reference_mesh, params,
                    start.coarse_grain, spec.units);
}

core::Parameters with_start_reference(const NetworkSpec& spec, core::Parameters params,
                                      bool reference_chosen, bool given) {
  if (!given && spec.generated() && !reference_chosen) params.reference = core::Reference::per_link;
  return params;
}

StudyStart study_start(const NetworkSpec& spec, core::Parameters params, bool reference_chosen,
                       const GivenStart* given) {
  params = with_start_reference(spec, params, reference_chosen, given != nullptr);
  StudyStart s{given ? given->network : make_network(spec, params.L0_nm), params};
  if (s.network.coarse_grain) s.parameters = params.coarse_grained(s.network.mean_link_nm);
  check_input_scale(spec, s.network, s.parameters, given);
  return s;
}

}  // namespace erythro::studies
