#pragma once
// The length unit of network files, and the check that a network read from a file has the scale
// of the model (docs/cli.md, "Mesh units and the scale check"). erythro works in nm; meshes from
// other tools come in um, m or no unit at all, and a file read at the wrong scale would be
// relaxed and stretched as a cell 1,000 times too small without a word.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/parameters.hpp"
#include "mesh/surface.hpp"

namespace erythro::studies {

class Scene;

// How the coordinates of a run's network files become nm: a unit, or (for dimensionless meshes)
// the total area the first file is scaled to; every file of the run gets the same factor, so a
// mesh and its reference mesh keep their relative size.
struct MeshUnits {
  std::optional<std::string> unit;  // "nm", "um" or "m"; unset: nm
  std::optional<double> scale_to_area_um2;
  bool skip_scale_check = false;

  // The keys `<table>.mesh_units`, `<table>.scale_to_area_um2` and `<table>.skip_scale_check`
  // over `defaults`; checked (throws erythro::Error naming the scene's line).
  static MeshUnits from_scene(const Scene& scene, const std::string& table, MeshUnits defaults);
  // Throws erythro::Error if the unit is unknown, the area not positive, or both are set;
  // `where` names the scene or the flags.
  void validate(const std::string& where) const;
  const std::string& name() const;  // the unit, "nm" if unset
  // nm per file unit for a mesh of `area` (file units^2): the unit's, or the area scaling's.
  double factor(double area) const;
  // What outputs record: {"mesh_units": "um"}, or {"scale_to_area_um2": 135}.
  nlohmann::json to_json() const;
};

// nm per unit of "nm", "um" or "m" (0 for anything else).
double nm_per_unit(const std::string& unit);

// Bands of the scale check, in the units they are documented in (docs/cli.md). With the global
// reference every link has the same L0: a network whose links average far from it is
// pre-stretched or pre-compressed as a whole (at 1.5 L0 a WLC link pulls with 1.9 times its force
// at L0), or a mesh at the wrong scale. Every network erythro generates averages within a few
// percent of its L0 (the paper's at L0 = 75 nm, coarse-grained ones at their own), the level-6
// icosahedron network at 0.82 L0.
constexpr double kMeanLinkMin = 2.0 / 3.0, kMeanLinkMax = 1.5;  // times L0
// With the per-link reference (or coarse-grained parameters, whose L0 follows the network) the
// links cannot tell the scale; the area can. Human red cells have 135 um^2 (Evans & Fung 1972;
// their diameter 7.82 +- 0.62 um, about +-16% in area). 80 to 250 um^2 keeps the healthy range
// with margin, spherocytes (10-20% less area) and macrocytes (up to about 50% more), and refuses
// any unit mix-up (a factor of 1e6 in area), meshes of unit size (about 13 um^2 read as um) and
// cells in simulation units read as um (tRBC-UQ's rbc_lwm_minimum.off: 452 um^2; its length
// unit is about 0.55 um, and tRBC-UQ scales it to 135 um^2 on loading).
constexpr double kCellAreaMin_um2 = 80, kCellAreaMax_um2 = 250;

// The scale check of a network read from `source`, before any study starts. With the global
// reference: the mean link length between kMeanLinkMin and kMeanLinkMax times L0, and every link
// below Lmax (when the link law has one and the WLC term is on); with `coarse_grained`
// parameters, whose L0 is the mean link, the total area within [kCellAreaMin_um2,
// kCellAreaMax_um2] instead of the mean, and every link below Lmax. With the per-link reference:
// the area.
// Throws erythro::Error saying what was found, what was expected and what to pass ("links
// average 0.17 nm against L0 = 75 nm ...: a mesh in um? pass --mesh-units um"). Nothing with
// units.skip_scale_check.
void check_scale(const std::string& source, const mesh::Topology& topology, const mesh::Points& x,
                 const core::Parameters& params, bool coarse_grained, const MeshUnits& units);
// The area part alone, for surfaces that carry no Eq. 1 parameters (erythro generate's meshes).
void check_cell_area(const std::string& source, const mesh::Topology& topology,
                     const mesh::Points& x, const MeshUnits& units, const std::string& why);

}  // namespace erythro::studies
