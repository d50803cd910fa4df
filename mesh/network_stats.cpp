#include "mesh/network_stats.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "base/format.hpp"
#include "mesh/cell_list.hpp"

namespace erythro::mesh {
namespace {

// The cell list bins by floor(x / side): a NaN or infinite coordinate would be undefined
// behaviour there, so refuse it first, naming the point.
void check_finite(const Points& x, const std::string& what) {
  for (Eigen::Index v = 0; v < x.cols(); ++v)
    if (!x.col(v).allFinite())
      throw Error(what + ": point " + std::to_string(v) + " has a non-finite coordinate");
}

}  // namespace

std::vector<Link> links_within(const Points& x, double cutoff_nm) {
  if (!(cutoff_nm > 0) || !std::isfinite(cutoff_nm))
    throw Error("links within a cutoff: the cutoff " + format_number(cutoff_nm) +
                " nm must be positive and finite");
  check_finite(x, "links within a cutoff");
  return CellList(x, cutoff_nm).pairs(x);
}

std::vector<int> link_degrees(int num_vertices, const std::vector<Link>& links) {
  if (num_vertices < 0)
    throw Error("link degrees: negative vertex count " + std::to_string(num_vertices));
  std::vector<int> degree(num_vertices, 0);
  for (size_t l = 0; l < links.size(); ++l) {
    const auto [a, b] = links[l];
    if (a < 0 || a >= num_vertices || b < 0 || b >= num_vertices)
      throw Error("link degrees: link " + std::to_string(l) + " (" + std::to_string(a) + ", " +
                  std::to_string(b) + ") has a vertex index out of range (there are " +
                  std::to_string(num_vertices) + " vertices)");
    if (a == b)
      throw Error("link degrees: link " + std::to_string(l) + " joins vertex " + std::to_string(a) +
                  " to itself");
    ++degree[a];
    ++degree[b];
  }
  return degree;
}

RadialDistribution radial_distribution(const Points& x, double area_nm2, double r_max_nm,
                                       int bins) {
  const std::string what = "radial distribution";
  const Eigen::Index n = x.cols();
  if (n < 2) throw Error(what + ": needs at least 2 points, got " + std::to_string(n));
  if (!(area_nm2 > 0) || !std::isfinite(area_nm2))
    throw Error(what + ": the area " + format_number(area_nm2) +
                " nm^2 must be positive and finite");
  if (!(r_max_nm > 0) || !std::isfinite(r_max_nm))
    throw Error(what + ": r_max " + format_number(r_max_nm) + " nm must be positive and finite");
  if (bins < 3)
    throw Error(what + ": needs at least 3 bins to locate extrema, got " + std::to_string(bins));
  check_finite(x, what);

  const double dr = r_max_nm / bins;
  std::vector<double> count(bins, 0.0);
  CellList(x, r_max_nm).for_each_pair(x, [&](int, int, double r2) {
    const int k = static_cast<int>(std::sqrt(r2) / dr);
    if (k < bins) count[k] += 2;  // the pair counts once from each end
  });

  // Ideal-gas count in the annulus [k dr, (k+1) dr): N rho pi ((k+1)^2 - k^2) dr^2, which is
  // exactly N rho 2 pi r_k dr at the bin centre r_k.
  RadialDistribution out;
  const double rho = static_cast<double>(n) / area_nm2;
  out.r_nm.resize(bins);
  out.g.resize(bins);
  for (int k = 0; k < bins; ++k) {
    out.r_nm[k] = (k + 0.5) * dr;
    out.g[k] = count[k] / (static_cast<double>(n) * rho * 2 * std::numbers::pi * out.r_nm[k] * dr);
  }

  // Light smoothing so that bin noise makes no spurious extremum.
  std::vector<double> s(bins);
  for (int k = 0; k < bins; ++k) {
    const int lo = std::max(k - 1, 0), hi = std::min(k + 1, bins - 1);
    double sum = 0;
    for (int j = lo; j <= hi; ++j) sum += out.g[j];
    s[k] = sum / (hi - lo + 1);
  }
  const int peak = static_cast<int>(std::max_element(s.begin(), s.end()) - s.begin());
  if (!(s[peak] > 0))
    throw Error(what + ": no pair of points is closer than r_max = " + format_number(r_max_nm) +
                " nm; raise r_max");
  out.first_peak_nm = out.r_nm[peak];

  // Walk down from the peak keeping the lowest point; it is the first minimum once g has
  // dropped by a fifth of the peak height (not a wiggle on the peak's flank) and has risen
  // again by a tenth of that drop (towards the second peak).
  double low = s[peak];
  int first = peak, last = peak;
  for (int k = peak + 1; k < bins; ++k) {
    if (s[k] < low) {
      low = s[k];
      first = last = k;
    } else if (s[k] == low) {
      last = k;  // a flat minimum, e.g. g = 0 between the shells of a lattice
    } else {
      const double drop = s[peak] - low;
      if (drop >= 0.2 * s[peak] && s[k] - low >= 0.1 * drop) {
        out.first_minimum_nm = 0.5 * (out.r_nm[first] + out.r_nm[last]);
        return out;
      }
    }
  }
  throw Error(what + ": g(r) has no minimum after its first peak at " +
              format_number(out.first_peak_nm) + " nm before r_max = " + format_number(r_max_nm) +
              " nm (it does not rise again towards a second peak); raise r_max");
}

}  // namespace erythro::mesh
