#include "convert.hpp"

#include <cstring>

#include "base/error.hpp"

namespace erythro::python {

namespace {
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using IntArray = py::array_t<int, py::array::c_style | py::array::forcecast>;

std::string shape_of(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}
}  // namespace

mesh::Points to_points(const py::handle& obj, const std::string& what, int expected_n) {
  const DoubleArray a = DoubleArray::ensure(obj);
  if (!a) throw Error(what + ": expected an (N, 3) array of numbers");
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw Error(what + ": expected an (N, 3) array, got shape " + shape_of(a));
  const int n = static_cast<int>(a.shape(0));
  if (expected_n >= 0 && n != expected_n)
    throw Error(what + ": expected " + std::to_string(expected_n) + " rows (one per vertex), got " +
                std::to_string(n));
  // Row-major N x 3 is column-major 3 x N: the same bytes.
  mesh::Points x(3, n);
  std::memcpy(x.data(), a.data(), sizeof(double) * 3 * n);
  return x;
}

py::array_t<double> from_points(const mesh::Points& x) {
  py::array_t<double> a({static_cast<py::ssize_t>(x.cols()), py::ssize_t{3}});
  std::memcpy(a.mutable_data(), x.data(), sizeof(double) * x.size());
  return a;
}

std::vector<mesh::Triangle> to_triangles(const py::handle& obj, const std::string& what) {
  const py::array raw = py::array::ensure(obj);
  if (!raw) throw Error(what + ": expected an (M, 3) array of vertex indices");
  // Integers only: a float array would be truncated silently by forcecast.
  if (raw.size() > 0 && raw.dtype().kind() != 'i' && raw.dtype().kind() != 'u')
    throw Error(what + ": expected integer vertex indices, got dtype " +
                std::string(py::str(raw.dtype())));
  const IntArray a = IntArray::ensure(raw);
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw Error(what + ": expected an (M, 3) array, got shape " + shape_of(a));
  std::vector<mesh::Triangle> t(a.shape(0));
  std::memcpy(t.data(), a.data(), sizeof(int) * 3 * t.size());
  return t;
}

py::array_t<int> from_triangles(const std::vector<mesh::Triangle>& t) {
  py::array_t<int> a({static_cast<py::ssize_t>(t.size()), py::ssize_t{3}});
  std::memcpy(a.mutable_data(), t.data(), sizeof(int) * 3 * t.size());
  return a;
}

py::array_t<int> from_links(const std::vector<mesh::Link>& links) {
  py::array_t<int> a({static_cast<py::ssize_t>(links.size()), py::ssize_t{2}});
  std::memcpy(a.mutable_data(), links.data(), sizeof(int) * 2 * links.size());
  return a;
}

py::object to_python(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null:
      return py::none();
    case nlohmann::json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(j.get<int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(j.get<uint64_t>());
    case nlohmann::json::value_t::number_float:
      return py::float_(j.get<double>());
    case nlohmann::json::value_t::string:
      return py::str(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& v : j) l.append(to_python(v));
      return l;
    }
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (const auto& [k, v] : j.items()) d[py::str(k)] = to_python(v);
      return d;
    }
    default:  // binary and discarded values: erythro's reports have none
      throw Error("JSON value of an unsupported type");
  }
}

py::object to_scipy_csr(const Eigen::SparseMatrix<double, Eigen::RowMajor>& m) {
  const auto nnz = static_cast<py::ssize_t>(m.nonZeros());
  const auto rows = static_cast<py::ssize_t>(m.rows());
  py::array_t<double> data(nnz);
  py::array_t<int> indices(nnz), indptr(rows + 1);
  std::memcpy(data.mutable_data(), m.valuePtr(), sizeof(double) * nnz);
  std::memcpy(indices.mutable_data(), m.innerIndexPtr(), sizeof(int) * nnz);
  std::memcpy(indptr.mutable_data(), m.outerIndexPtr(), sizeof(int) * (rows + 1));
  const py::object csr = py::module_::import("scipy.sparse").attr("csr_matrix");
  return csr(py::make_tuple(data, indices, indptr),
             py::arg("shape") = py::make_tuple(rows, m.cols()));
}

std::optional<std::string> as_path(const py::handle& obj) {
  if (py::isinstance<py::str>(obj)) return obj.cast<std::string>();
  const py::object pathlike = py::module_::import("os").attr("PathLike");
  if (py::isinstance(obj, pathlike))
    return py::module_::import("os").attr("fspath")(obj).cast<std::string>();
  return std::nullopt;
}

}  // namespace erythro::python
