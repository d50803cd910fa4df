#pragma once
// Optical-tweezers experiments (axial and transverse diameter against force) and the
// comparison of a computed force ramp with them.
#include <string>
#include <vector>

namespace erythro::studies {

struct TweezersPoint {
  double force_pN, axial_um, axial_err_um, transverse_um, transverse_err_um;
};

// Reads a CSV with the header columns force_pN, axial_um, axial_err_um, transverse_um and
// transverse_err_um (any order, other columns ignored). An empty error cell (a bar the source does
// not give) reads as NaN: the point is compared, but not weighted or counted within bars. Throws
// erythro::Error naming the file
// and line of a missing column, a malformed or non-finite number, or a short row.
std::vector<TweezersPoint> read_tweezers_csv(const std::string& path);

// The computed curve, interpolated linearly in the force at each experimental force inside its
// range: model values and the differences model - experiment. Points outside are left out.
struct Comparison {
  TweezersPoint experiment;
  double axial_model_um, transverse_model_um;
};
std::vector<Comparison> compare(const std::vector<TweezersPoint>& model,
                                const std::vector<TweezersPoint>& experiment);

}  // namespace erythro::studies
