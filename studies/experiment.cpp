#include "studies/experiment.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>

#include "base/csv.hpp"
#include "base/error.hpp"

namespace erythro::studies {

std::vector<TweezersPoint> read_tweezers_csv(const std::string& path) {
  const std::vector<CsvRow> rows = read_numeric_csv(
      path, {"force_pN", "axial_um", "axial_err_um", "transverse_um", "transverse_err_um"},
      "the experiment file", {"axial_err_um", "transverse_err_um"});
  if (rows.empty()) throw Error(path + ": no data rows");
  std::vector<TweezersPoint> points;
  for (const CsvRow& r : rows) {
    const std::vector<double>& v = r.values;
    points.push_back({v[0], v[1], v[2], v[3], v[4]});
  }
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
