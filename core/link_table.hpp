#pragma once
// A measured (or computed) single-molecule force-extension curve f(L) for the tabulated link
// law (Parameters::link_law = LinkLaw::tabulated). The paper's discussion after Fig. 8 notes that
// its formulation "allows easy replacement of the WLC relation Eq. 8 by any other
// single-molecule force-displacement response that can be measured experimentally"; this is that
// replacement.
//
// Interpolation: a monotone C1 piecewise-cubic Hermite force (Fritsch & Carlson, SIAM J. Numer.
// Anal. 17:238 (1980), with the Fritsch & Butland (1984) weighted-harmonic-mean slopes of
// PCHIP), so that the interpolant adds no wiggles to measured data and its stiffness f' is
// continuous (Newton needs that). The energy is the exact integral of that cubic,
// V(L) = int_0^L f, a quartic per interval, so V is C2 and V, V' = f, V'' = f' come from the same
// expressions. On a uniform table of spacing h and a smooth f the force error is O(h^3) and the
// energy error O(h^4) (the slope errors telescope in the integral).
#include <memory>
#include <string>
#include <vector>

namespace erythro::core {

class LinkTable {
 public:
  // Knots: extensions in nm, strictly increasing from exactly 0; forces in pN, finite (any sign,
  // not necessarily monotone). At least two knots. `source` names the table in error messages.
  // Throws erythro::Error naming `source` and the offending row (1-based) otherwise.
  LinkTable(std::vector<double> extension_nm, std::vector<double> force_pN,
            std::string source = "link table");

  const std::string& source() const { return source_; }
  int size() const { return static_cast<int>(e_.size()); }
  const std::vector<double>& extension_nm() const { return e_; }
  const std::vector<double>& force_pN() const { return f_; }
  // The last extension: the law is defined on [0, max_extension) and is +infinity beyond.
  double max_extension_nm() const { return e_.back(); }

  // V(u) = int_0^u f (pN nm) and f(u) (pN); with `dforce`, also f'(u) (pN/nm). For u in
  // [0, max_extension); the caller checks the domain.
  double eval(double u, double& force, double* dforce = nullptr) const {
    const int k = interval(u);
    const double h = e_[k + 1] - e_[k];
    const double t = (u - e_[k]) * inv_h_[k];
    const double f0 = f_[k], f1 = f_[k + 1], m0 = h * d_[k], m1 = h * d_[k + 1];
    const double t2 = t * t, t3 = t2 * t;
    // Cubic Hermite basis h00, h10, h01, h11 and their integrals from 0 to t.
    force = (2 * t3 - 3 * t2 + 1) * f0 + (t3 - 2 * t2 + t) * m0 + (3 * t2 - 2 * t3) * f1 +
            (t3 - t2) * m1;
    if (dforce)
      *dforce = ((6 * t2 - 6 * t) * (f0 - f1) + (3 * t2 - 4 * t + 1) * m0 + (3 * t2 - 2 * t) * m1) *
                inv_h_[k];
    const double t4 = t2 * t2;
    return E_[k] + h * ((0.5 * t4 - t3 + t) * f0 + (0.25 * t4 - 2 * t3 / 3 + 0.5 * t2) * m0 +
                        (t3 - 0.5 * t4) * f1 + (0.25 * t4 - t3 / 3) * m1);
  }

 private:
  // The interval [e_k, e_{k+1}] holding u (the first or the last for u outside the knots).
  int interval(double u) const;

  std::string source_;
  std::vector<double> e_, f_;
  std::vector<double> d_;      // slopes f'(e_k) of the monotone cubic
  std::vector<double> E_;      // energies V(e_k) = int_0^{e_k} f
  std::vector<double> inv_h_;  // 1 / (e_{k+1} - e_k)
  double inv_spacing_ = 0;     // > 0 if the knots are uniformly spaced (direct indexing)
};

// Reads a force-extension table from a CSV file: a header naming the columns `extension_nm` and
// `force_pN` (in any order; other columns are ignored), then one row per knot; blank lines are
// skipped. Strict: a missing or repeated column, a cell that is not a finite number, a first
// extension other than 0, or extensions that do not strictly increase throw erythro::Error
// naming the file and the line ("table.csv:7: ...").
std::shared_ptr<const LinkTable> read_link_table_csv(const std::string& path);

}  // namespace erythro::core
