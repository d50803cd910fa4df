#include "studies/experiment.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>

#include "mesh/csv.hpp"
#include "mesh/error.hpp"

namespace erythro::studies {

std::vector<TweezersPoint> read_tweezers_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open the experiment file");
  std::string line;
  if (!std::getline(in, line)) throw Error(path + ": empty file, expected a CSV header");
  const std::vector<std::string> header = split_csv_line(line);
  const std::array<const char*, 5> names = {"force_pN", "axial_um", "axial_err_um", "transverse_um",
                                            "transverse_err_um"};
  std::array<size_t, 5> col{};
  for (size_t k = 0; k < names.size(); ++k) {
    const auto it = std::find(header.begin(), header.end(), names[k]);
    if (it == header.end()) throw Error(path + ":1: the header has no column '" + names[k] + "'");
    col[k] = static_cast<size_t>(it - header.begin());
  }
  std::vector<TweezersPoint> points;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::vector<std::string> cells = split_csv_line(line);
    std::array<double, 5> v{};
    for (size_t k = 0; k < names.size(); ++k) {
      const std::string where = path + ":" + std::to_string(number) + ": ";
      if (col[k] >= cells.size())
        throw Error(where + "the row has no value for '" + names[k] + "'");
      size_t used = 0;
      try {
        v[k] = std::stod(cells[col[k]], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != cells[col[k]].size() || !std::isfinite(v[k]))
        throw Error(where + "'" + cells[col[k]] + "' is not a number (" + names[k] + ")");
    }
    points.push_back({v[0], v[1], v[2], v[3], v[4]});
  }
  if (points.empty()) throw Error(path + ": no data rows");
  return points;
}

std::vector<Comparison> compare(const std::vector<TweezersPoint>& model,
                                const std::vector<TweezersPoint>& experiment) {
  std::vector<Comparison> out;
  for (const TweezersPoint& e : experiment)
    for (size_t k = 0; k + 1 < model.size(); ++k) {
      const TweezersPoint &a = model[k], &b = model[k + 1];
      if (e.force_pN < a.force_pN || e.force_pN > b.force_pN || !(b.force_pN > a.force_pN))
        continue;
      const double w = (e.force_pN - a.force_pN) / (b.force_pN - a.force_pN);
      out.push_back({e, a.axial_um + w * (b.axial_um - a.axial_um),
                     a.transverse_um + w * (b.transverse_um - a.transverse_um)});
      break;
    }
  return out;
}

}  // namespace erythro::studies
