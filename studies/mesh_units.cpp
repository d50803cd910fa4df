#include "studies/mesh_units.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <vector>

#include "base/error.hpp"
#include "base/format.hpp"
#include "studies/scene.hpp"

namespace erythro::studies {
namespace {

const std::vector<std::string> kUnits = {"nm", "um", "m"};

// Measured values to 4 digits, parameters (L0, Lmax: given, not measured) to 6.
std::string num(double v) {
  return format_number(v, 4);
}
std::string param(double v) {
  return format_number(v);
}

const char* const kSkip = " (--skip-scale-check proceeds anyway)";
const char* const kUnitOrArea =
    "pass --mesh-units nm, um or m for the file's unit, or --scale-to-area A_um2 for a "
    "dimensionless mesh (a human red cell: 135 um^2)";

bool in_area_band(double area_um2) {
  return area_um2 >= kCellAreaMin_um2 && area_um2 <= kCellAreaMax_um2;
}

// How much larger the network would be, read in `unit` instead of in the run's unit.
double rescale(const MeshUnits& units, const std::string& unit) {
  return nm_per_unit(unit) / nm_per_unit(units.name());
}

struct LinkStats {
  double mean_nm = 0;
  int beyond_lmax = 0;  // links at or beyond Lmax
  int longest = 0;      // the longest link's index
  double longest_nm = 0;
};

LinkStats link_stats(const mesh::Topology& t, const mesh::Points& x, double lmax_nm) {
  LinkStats s;
  for (int i = 0; i < t.num_links(); ++i) {
    const auto& l = t.links()[i];
    const double len = (x.col(l[0]) - x.col(l[1])).norm();
    s.mean_nm += len / t.num_links();
    if (lmax_nm > 0 && len >= lmax_nm) ++s.beyond_lmax;
    if (len > s.longest_nm) {
      s.longest_nm = len;
      s.longest = i;
    }
  }
  return s;
}

std::string link_name(const mesh::Topology& t, int i) {
  return "link " + std::to_string(i) + " (" + std::to_string(t.links()[i][0]) + "-" +
         std::to_string(t.links()[i][1]) + ")";
}

// What to pass when the links do not fit L0: another unit in which they do; else another unit
// (or this one) in which the cell has a red cell's area, but then too few or too many vertices
// for one L0, so the per-link reference; else a unit or an area.
std::string link_hint(const MeshUnits& units, double mean_nm, double area_um2, double L0) {
  const bool scaled = units.scale_to_area_um2.has_value();
  if (!scaled)
    for (const std::string& u : kUnits) {
      const double m = mean_nm * rescale(units, u) / L0;
      if (u != units.name() && m >= kMeanLinkMin && m <= kMeanLinkMax)
        return "a mesh in " + u + "? pass --mesh-units " + u;
    }
  for (const std::string& u : kUnits) {
    if (scaled && u != units.name()) continue;
    const double s = rescale(units, u);
    if (!in_area_band(area_um2 * s * s)) continue;
    const std::string length = mean_nm * s > L0 ? "long" : "short";
    const std::string per_link =
        "--reference per_link (each link stress-free at its own length), or coarse-grained "
        "parameters (a scene's network.coarse_grain = true)";
    if (u != units.name())
      return "a mesh in " + u + "? pass --mesh-units " + u + "; its area is then " +
             num(area_um2 * s * s) + " um^2, a red cell's, and its links average " +
             num(mean_nm * s) + " nm, too " + length + " for one L0 of " + param(L0) + " nm: add " +
             per_link;
    return "its area, " + num(area_um2) + " um^2, is a red cell's, but its links are too " +
           length + " for one L0: pass " + per_link;
  }
  return scaled ? "pass a --scale-to-area of a red cell (" + num(kCellAreaMin_um2) + " to " +
                      num(kCellAreaMax_um2) + " um^2)"
                : kUnitOrArea;
}

std::string area_hint(const MeshUnits& units, double area_um2) {
  if (units.scale_to_area_um2) return "pass a --scale-to-area within that range";
  for (const std::string& u : kUnits) {
    const double s = rescale(units, u);
    if (u != units.name() && in_area_band(area_um2 * s * s))
      return "a mesh in " + u + "? pass --mesh-units " + u;
  }
  return kUnitOrArea;
}

}  // namespace

double nm_per_unit(const std::string& unit) {
  if (unit == "nm") return 1;
  if (unit == "um") return 1e3;
  if (unit == "m") return 1e9;
  return 0;
}

const std::string& MeshUnits::name() const {
  static const std::string nm = "nm";
  return unit ? *unit : nm;
}

void MeshUnits::validate(const std::string& where) const {
  if (unit && nm_per_unit(*unit) == 0)
    throw Error(where + ": mesh units must be nm, um or m, not \"" + *unit + "\"");
  if (scale_to_area_um2 && !(std::isfinite(*scale_to_area_um2) && *scale_to_area_um2 > 0))
    throw Error(where + ": the area to scale to must be positive (um^2), not " +
                num(*scale_to_area_um2));
  if (unit && scale_to_area_um2)
    throw Error(where +
                ": mesh units and a scale-to-area exclude each other (the area sets the scale)");
}

MeshUnits MeshUnits::from_scene(const Scene& scene, const std::string& table, MeshUnits d) {
  const std::string units_key = table + ".mesh_units", area_key = table + ".scale_to_area_um2";
  if (auto v = scene.string(units_key)) {
    d.unit = *v;
    d.validate(scene.where(units_key));
  }
  if (auto v = scene.number(area_key)) {
    d.scale_to_area_um2 = *v;
    d.validate(scene.where(area_key));
  }
  if (auto v = scene.boolean(table + ".skip_scale_check")) d.skip_scale_check = *v;
  return d;
}

double MeshUnits::factor(double area) const {
  if (scale_to_area_um2) return std::sqrt(*scale_to_area_um2 * 1e6 / area);
  return nm_per_unit(name());
}

nlohmann::json MeshUnits::to_json() const {
  if (scale_to_area_um2) return {{"scale_to_area_um2", *scale_to_area_um2}};
  return {{"mesh_units", name()}};
}

void check_cell_area(const std::string& source, const mesh::Topology& topology,
                     const mesh::Points& x, const MeshUnits& units, const std::string& why) {
  if (units.skip_scale_check) return;
  const double area_um2 = mesh::total_area(topology, x) * 1e-6;
  if (in_area_band(area_um2)) return;
  throw Error(source + ": the cell's area is " + num(area_um2) +
              " um^2, outside the range of red blood cells (" + num(kCellAreaMin_um2) + " to " +
              num(kCellAreaMax_um2) + " um^2) that " + why +
              " is checked against: " + area_hint(units, area_um2) + kSkip);
}

void check_scale(const std::string& source, const mesh::Topology& topology, const mesh::Points& x,
                 const core::Parameters& p, bool coarse_grained, const MeshUnits& units) {
  if (units.skip_scale_check) return;
  if (p.reference == core::Reference::per_link)
    return check_cell_area(source, topology, x, units, "the per-link reference");
  if (coarse_grained)
    check_cell_area(source, topology, x, units,
                    "coarse-grained parameters (L0 follows the network)");
  // Lmax bounds the WLC, FENE and hardening laws (the tabulated law's is its table's, left to
  // the energy's own domain check); a WLC term that is off checks no length.
  const bool has_lmax = p.link_law != core::LinkLaw::tabulated && p.scale_wlc > 0;
  const double L0 = p.L0_nm, lmax = has_lmax ? p.lmax_nm() : 0;
  const LinkStats s = link_stats(topology, x, lmax);
  const double ratio = s.mean_nm / L0;
  // Coarse-grained, L0 is the network's mean link: only single links can be out of range.
  const bool mean_fits = coarse_grained || (ratio >= kMeanLinkMin && ratio <= kMeanLinkMax);
  if (mean_fits && s.beyond_lmax == 0) return;
  const std::string beyond = std::to_string(s.beyond_lmax) + " link" +
                             (s.beyond_lmax > 1 ? "s are" : " is") +
                             " at or beyond Lmax = " + param(lmax) +
                             " nm, where the WLC energy (Eq. 9) is infinite (the " + "longest, " +
                             link_name(topology, s.longest) + ", is " + num(s.longest_nm) + " nm)";
  const std::string average =
      "links average " + num(s.mean_nm) + " nm against L0 = " + param(L0) + " nm";
  if (mean_fits)
    throw Error(source + ": " + beyond + ", though the " + average +
                ": the network is too irregular for one L0: pass --reference per_link (each "
                "link stress-free at its own length)" +
                kSkip);
  const double area_um2 = mesh::total_area(topology, x) * 1e-6;
  throw Error(source + ": " + average + " (the global reference expects " +
              param(kMeanLinkMin * L0) + " to " + param(kMeanLinkMax * L0) + " nm)" +
              (s.beyond_lmax > 0 ? "; " + beyond : std::string()) + ": " +
              link_hint(units, s.mean_nm, area_um2, L0) + kSkip);
}

}  // namespace erythro::studies
