#pragma once
// Statistics of random ("liquefied") spectrin networks (paper Figs. 2-3): the R_C link rule
// ("two vertices are considered connected if their separation is <103 nm"), the degree of each
// junction, and the radial distribution function g(r) whose first minimum is the paper's recipe
// for R_C ("the minimum between the first and second peaks of the radial distribution
// function"). Plus the files that show them: links as VTK lines, vertices as CSV.
#include <string>
#include <utility>
#include <vector>

#include "mesh/io.hpp"
#include "mesh/surface.hpp"

namespace erythro::mesh {

// All pairs {i<j} of columns of x closer than cutoff_nm (3-D distance, strictly less), sorted.
// Throws erythro::Error if the cutoff is not positive and finite or a point is not finite.
std::vector<Link> links_within(const Points& x, double cutoff_nm);

// Number of links at each of num_vertices vertices. Throws erythro::Error naming the link if an
// index is out of range or a link joins a vertex to itself.
std::vector<int> link_degrees(int num_vertices, const std::vector<Link>& links);

// g(r) of points spread over a surface, normalised by the 2-D ideal-gas count: bin k holds
// (number of ordered pairs i != j with r in bin k) / (N rho 2 pi r_k dr), rho = N / area, so an
// uncorrelated liquid has g = 1 (on a curved surface, up to corrections of order (r/R)^2; r is
// the 3-D chord distance).
struct RadialDistribution {
  std::vector<double> r_nm;  // bin centres, (k + 1/2) dr with dr = r_max / bins
  std::vector<double> g;     // raw (unsmoothed) g at the bin centres
  // Located on g smoothed by a 3-bin moving average: the first peak is the global maximum; the
  // first minimum is the lowest point after it, accepted once g has dropped below the peak by
  // at least a fifth of the peak height and then risen again by at least a tenth of that drop
  // (the next maximum is ahead). A flat minimum (g = 0 between the shells of a lattice) gives
  // the middle of the flat run.
  double first_peak_nm = 0, first_minimum_nm = 0;
};

// Throws erythro::Error if there are fewer than 2 points, a point is not finite, the area or
// r_max is not positive, bins < 3, or g has no first minimum below r_max (g never rises again
// after the first peak, or has no peak at all: the message says to raise r_max). Bins of about
// a twentieth of the spacing suit a liquid; much finer ones resolve structure inside a shell
// (1.5 nm bins split the icosahedron network's links, 68-72 and 77-82 nm long at a 75 nm
// mean), and the "minimum" is then a gap inside the first shell.
RadialDistribution radial_distribution(const Points& x, double area_nm2, double r_max_nm, int bins);

// The network as VTK XML PolyData for ParaView: one vertex cell per point and one line cell per
// link, the point field "degree" (link degree) always, plus `point_fields` (one value or vector
// per point). Atomic like every writer of mesh/io. Throws erythro::Error if a field has the
// wrong size or clashes with "degree", a link index is out of range or joins a point to itself,
// or a point is not finite.
void write_links_vtp(const std::string& path, const Points& x, const std::vector<Link>& links,
                     const std::vector<Field>& point_fields = {});

// One line per point: header "x_nm,y_nm,z_nm,<names...>", then the coordinates (shortest exact
// text) and the integer columns. Atomic. Throws erythro::Error if a column has the wrong size, a
// name is empty, repeated or not a plain CSV cell, or a point is not finite.
void write_vertices_csv(const std::string& path, const Points& x,
                        const std::vector<std::pair<std::string, std::vector<int>>>& int_columns);

// (The two writers are defined in io.cpp, beside write_vtp, whose VTK and number-formatting
// helpers they share.)

}  // namespace erythro::mesh
