#include "core/link_table.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "base/csv.hpp"
#include "base/error.hpp"
#include "base/format.hpp"

namespace erythro::core {

namespace {

// Fritsch-Butland / PCHIP end slope: the one-sided three-point estimate, kept shape-preserving
// (zero if it points against the first secant, at most 3 times the secant where the data turn).
double end_slope(double h0, double h1, double s0, double s1) {
  double d = ((2 * h0 + h1) * s0 - h0 * s1) / (h0 + h1);
  if (std::signbit(d) != std::signbit(s0) || s0 == 0) {
    d = 0;
  } else if (std::signbit(s0) != std::signbit(s1) && std::abs(d) > 3 * std::abs(s0)) {
    d = 3 * s0;
  }
  return d;
}

}  // namespace

LinkTable::LinkTable(std::vector<double> extension_nm, std::vector<double> force_pN,
                     std::string source)
    : source_(std::move(source)), e_(std::move(extension_nm)), f_(std::move(force_pN)) {
  if (e_.size() != f_.size())
    throw Error(source_ + ": " + std::to_string(e_.size()) + " extensions but " +
                std::to_string(f_.size()) + " forces");
  if (e_.size() < 2)
    throw Error(source_ + ": a force-extension table needs at least two rows, it has " +
                std::to_string(e_.size()));
  const int n = size();
  for (int k = 0; k < n; ++k) {
    const std::string row = source_ + ": row " + std::to_string(k + 1) + ": ";
    if (!std::isfinite(e_[k]) || !std::isfinite(f_[k]))
      throw Error(row + "extension and force must be finite numbers");
    if (k == 0 && e_[0] != 0)
      throw Error(row + "the first extension must be 0 nm (the energy is the integral of the " +
                  "force from 0), not " + format_number(e_[0], 12));
    if (k > 0 && !(e_[k] > e_[k - 1]))
      throw Error(row + "extension " + format_number(e_[k], 12) +
                  " nm does not exceed the previous " + format_number(e_[k - 1], 12) +
                  " nm (extensions must strictly increase)");
  }
  // Secants and monotone slopes (Fritsch & Butland 1984, as in PCHIP): at an interior knot the
  // weighted harmonic mean of the adjacent secants, or 0 where the data have an extremum.
  std::vector<double> h(n - 1), s(n - 1);
  inv_h_.resize(n - 1);
  for (int k = 0; k + 1 < n; ++k) {
    h[k] = e_[k + 1] - e_[k];
    inv_h_[k] = 1.0 / h[k];
    s[k] = (f_[k + 1] - f_[k]) * inv_h_[k];
  }
  d_.assign(n, 0.0);
  if (n == 2) {
    d_[0] = d_[1] = s[0];  // a straight line
  } else {
    for (int k = 1; k + 1 < n; ++k) {
      if (s[k - 1] * s[k] <= 0) continue;
      const double w1 = 2 * h[k] + h[k - 1], w2 = h[k] + 2 * h[k - 1];
      d_[k] = (w1 + w2) / (w1 / s[k - 1] + w2 / s[k]);
    }
    d_[0] = end_slope(h[0], h[1], s[0], s[1]);
    d_[n - 1] = end_slope(h[n - 2], h[n - 3], s[n - 2], s[n - 3]);
  }
  // Energies at the knots: the exact integral of each cubic, h (f0 + f1)/2 + h^2 (d0 - d1)/12.
  E_.assign(n, 0.0);
  for (int k = 0; k + 1 < n; ++k)
    E_[k + 1] = E_[k] + h[k] * 0.5 * (f_[k] + f_[k + 1]) + h[k] * h[k] * (d_[k] - d_[k + 1]) / 12;
  // Uniform knots (to rounding) are found by one multiplication instead of a bisection.
  const double spacing = e_.back() / (n - 1);
  bool uniform = true;
  for (int k = 0; k < n && uniform; ++k) uniform = std::abs(e_[k] - k * spacing) <= 1e-9 * spacing;
  inv_spacing_ = uniform ? 1.0 / spacing : 0.0;
}

int LinkTable::interval(double u) const {
  const int last = size() - 2;
  int k;
  if (inv_spacing_ > 0) {
    k = std::clamp(static_cast<int>(u * inv_spacing_), 0, last);
    // The knots are uniform only to rounding: step to the interval that holds u exactly.
    if (k > 0 && u < e_[k]) --k;
    if (k < last && u >= e_[k + 1]) ++k;
  } else {
    k = static_cast<int>(std::upper_bound(e_.begin(), e_.end(), u) - e_.begin()) - 1;
    k = std::clamp(k, 0, last);
  }
  return k;
}

std::shared_ptr<const LinkTable> read_link_table_csv(const std::string& path) {
  const std::vector<CsvRow> rows =
      read_numeric_csv(path, {"extension_nm", "force_pN"}, "the link force-extension table");
  std::vector<double> e, f;
  for (size_t k = 0; k < rows.size(); ++k) {
    const double ext = rows[k].values[0];
    const std::string where = path + ":" + std::to_string(rows[k].line) + ": ";
    if (k == 0 && ext != 0)
      throw Error(where + "the first extension must be 0 nm (the energy is the integral of the " +
                  "force from 0), not " + format_number(ext, 12));
    if (k > 0 && !(ext > e.back()))
      throw Error(where + "extension " + format_number(ext, 12) + " nm does not exceed " +
                  format_number(e.back(), 12) + " nm on line " + std::to_string(rows[k - 1].line) +
                  " (extensions must strictly increase)");
    e.push_back(ext);
    f.push_back(rows[k].values[1]);
  }
  if (e.size() < 2)
    throw Error(path + ": a force-extension table needs at least two data rows, it has " +
                std::to_string(e.size()));
  return std::make_shared<const LinkTable>(std::move(e), std::move(f), path);
}

}  // namespace erythro::core
