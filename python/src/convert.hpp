#pragma once
// Conversions between erythro's C++ types and Python's: positions (3xN columns in C++, an Nx3
// numpy array in Python: the same bytes), triangles, JSON reports (as dicts) and the
// scipy.sparse form of the Hessian.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/SparseCore>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mesh/surface.hpp"

namespace erythro::python {

namespace py = pybind11;

// An Nx3 array of float64 (anything numpy converts) as positions; throws erythro::Error naming
// `what` if its shape is not (N, 3) or `expected_n` (>= 0) does not match.
mesh::Points to_points(const py::handle& array, const std::string& what, int expected_n = -1);
py::array_t<double> from_points(const mesh::Points& x);

std::vector<mesh::Triangle> to_triangles(const py::handle& array, const std::string& what);
py::array_t<int> from_triangles(const std::vector<mesh::Triangle>& t);
py::array_t<int> from_links(const std::vector<mesh::Link>& links);

// JSON to the equivalent Python objects (dict, list, str, int, float, bool, None).
py::object to_python(const nlohmann::json& j);

// A scipy.sparse.csr_matrix of a matrix with its full (not upper-triangle) pattern.
py::object to_scipy_csr(const Eigen::SparseMatrix<double, Eigen::RowMajor>& m);

// A str or os.PathLike as a path, else nullopt.
std::optional<std::string> as_path(const py::handle& obj);

}  // namespace erythro::python
