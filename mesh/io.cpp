#include "mesh/io.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>

#include "base/atomic_file.hpp"
#include "mesh/io_text.hpp"
#include "mesh/network_stats.hpp"
#include "mesh/self_intersection.hpp"

namespace erythro::mesh {
namespace {

using detail::LineReader;
using detail::lower_extension;
using detail::parse_number;
using detail::Parsed;
using detail::quote;
using detail::read_file;
using detail::str;
using detail::to_points;
using detail::Tokens;

double parse_coordinate(const LineReader& r, std::string_view tok) {
  double v = 0;
  const Parsed p = parse_number(tok, v);
  if (p == Parsed::invalid) r.fail("coordinate " + quote(tok) + " is not a number");
  if (p == Parsed::out_of_range || !std::isfinite(v))
    r.fail("coordinate " + quote(tok) + " is not a finite number");
  return v;
}

long long parse_integer(const LineReader& r, std::string_view tok, const std::string& what) {
  long long v = 0;
  if (parse_number(tok, v) != Parsed::ok) r.fail(what + " " + quote(tok) + " is not an integer");
  return v;
}

// Vertex and face counts become int indices (the Topology's index type).
int parse_count(const LineReader& r, std::string_view tok, const std::string& what) {
  const long long n = parse_integer(r, tok, what);
  if (n < 0 || n > INT_MAX) r.fail(what + " " + str(n) + " is out of range");
  return static_cast<int>(n);
}

// Checked here, where the line or element is known, rather than only in make_surface.
template <class Context>
int checked_index(const Context& c, long long i, int num_vertices) {
  if (i < 0 || i >= num_vertices)
    c.fail("vertex index " + str(i) + " is out of range (there are " + str(num_vertices) +
           " vertices, numbered from 0)");
  return static_cast<int>(i);
}

}  // namespace

FaceList read_off(const std::string& path) {
  return parse_off(read_file(path), path);
}

FaceList parse_off(std::string_view text, const std::string& path) {
  LineReader r(text, path, /*hash_comments=*/true);
  Tokens tok;
  if (!r.next(tok)) r.fail("file is empty (expected an OFF header)");
  // The "OFF" keyword is optional, and some writers put the counts on the same line.
  if (tok[0] == "OFF") {
    tok.erase(tok.begin());
    if (!tok.empty() && tok[0] == "BINARY") r.fail("binary OFF is not supported, only ASCII");
    if (tok.empty() && !r.next(tok)) r.fail("file ends before the counts line");
  } else if (tok[0].find("OFF") != std::string_view::npos) {
    r.fail("unsupported OFF variant " + quote(tok[0]) + " (only plain OFF is read)");
  }
  if (tok.size() != 3) r.fail("expected 3 counts (vertices faces edges), found " + str(tok.size()));
  const int nv = parse_count(r, tok[0], "vertex count");
  const int nf = parse_count(r, tok[1], "face count");
  parse_count(r, tok[2], "edge count");  // informational in OFF; checked for syntax only

  std::vector<double> xyz;
  // A vertex line takes at least 6 bytes: never reserve more than the file can hold.
  xyz.reserve(3 * std::min<size_t>(nv, text.size() / 6));
  for (int v = 0; v < nv; ++v) {
    if (!r.next(tok)) r.fail("file ends after " + str(v) + " of " + str(nv) + " vertices");
    if (tok.size() != 3) r.fail("expected 3 coordinates, found " + str(tok.size()));
    for (std::string_view t : tok) xyz.push_back(parse_coordinate(r, t));
  }
  FaceList out;
  out.x = to_points(xyz);
  for (int f = 0; f < nf; ++f) {
    if (!r.next(tok)) r.fail("file ends after " + str(f) + " of " + str(nf) + " faces");
    const long long n = parse_integer(r, tok[0], "face vertex count");
    if (n != 3)
      r.fail("face " + str(f) + " has " + str(n) + " vertices; only triangles are supported");
    if (tok.size() != 4)
      r.fail("expected 3 vertex indices after '3', found " + str(tok.size() - 1));
    Triangle t;
    for (int k = 0; k < 3; ++k)
      t[k] = checked_index(r, parse_integer(r, tok[k + 1], "vertex index"), nv);
    out.triangles.push_back(t);
  }
  if (r.next(tok)) r.fail("unexpected data after the last of the " + str(nf) + " faces");
  return out;
}

// ---------------------------------------------------------------------------------------------
// PLY
namespace {

struct ScalarType {
  std::string_view name, alias;
  int size;
  bool integer;
  long long lo, hi;  // range of an integer type
};
constexpr ScalarType kScalarTypes[] = {
    {"char", "int8", 1, true, INT8_MIN, INT8_MAX},
    {"uchar", "uint8", 1, true, 0, UINT8_MAX},
    {"short", "int16", 2, true, INT16_MIN, INT16_MAX},
    {"ushort", "uint16", 2, true, 0, UINT16_MAX},
    {"int", "int32", 4, true, INT32_MIN, INT32_MAX},
    {"uint", "uint32", 4, true, 0, UINT32_MAX},
    {"float", "float32", 4, false, 0, 0},
    {"double", "float64", 8, false, 0, 0},
};

int scalar_type(const LineReader& r, std::string_view name) {
  for (int i = 0; i < static_cast<int>(std::size(kScalarTypes)); ++i)
    if (name == kScalarTypes[i].name || name == kScalarTypes[i].alias) return i;
  r.fail("unknown property type " + quote(name));
}

enum class Role { skip, x, y, z, indices };

struct PlyProperty {
  std::string name;
  int type;             // index into kScalarTypes: the value type, or the item type of a list
  int count_type = -1;  // the list length's type; -1 for a scalar property
  Role role = Role::skip;
};

struct PlyElement {
  std::string name;
  long long count;
  std::vector<PlyProperty> properties;
  int line = 0;  // of its 'element' line
};

// An element without properties takes no bytes in binary and no line in ascii: its count could
// not be checked against the data (and a huge one would loop for nothing).
void check_has_properties(const LineReader& r, const PlyElement& e) {
  if (e.count > 0 && e.properties.empty())
    r.fail_at(e.line, "element " + quote(e.name) + " has no properties");
}

enum class PlyFormat { ascii, binary_little_endian, binary_big_endian };

struct PlyHeader {
  PlyFormat format;
  std::vector<PlyElement> elements;
  int num_vertices = 0;
};

PlyHeader read_ply_header(LineReader& r) {
  Tokens tok;
  if (!r.next(tok) || tok.size() != 1 || tok[0] != "ply")
    r.fail("not a PLY file (the first line must be 'ply')");
  PlyHeader h;
  bool have_format = false;
  for (;;) {
    if (!r.next(tok)) r.fail("the header ends without 'end_header'");
    const std::string_view key = tok[0];
    if (key == "comment" || key == "obj_info") continue;
    if (key == "end_header" && tok.size() == 1) {
      if (!h.elements.empty()) check_has_properties(r, h.elements.back());
      break;
    }
    if (key == "format") {
      if (have_format) r.fail("a second 'format' line");
      if (tok.size() != 3) r.fail("expected 'format <type> 1.0'");
      if (tok[1] == "ascii")
        h.format = PlyFormat::ascii;
      else if (tok[1] == "binary_little_endian")
        h.format = PlyFormat::binary_little_endian;
      else if (tok[1] == "binary_big_endian")
        h.format = PlyFormat::binary_big_endian;
      else
        r.fail("unknown format " + quote(tok[1]) +
               " (expected ascii, binary_little_endian or binary_big_endian)");
      if (tok[2] != "1.0") r.fail("unsupported PLY version " + quote(tok[2]) + " (expected 1.0)");
      have_format = true;
    } else if (key == "element") {
      if (!have_format) r.fail("'element' before the 'format' line");
      if (tok.size() != 3) r.fail("expected 'element <name> <count>'");
      if (!h.elements.empty()) check_has_properties(r, h.elements.back());
      PlyElement e{str(tok[1]), parse_integer(r, tok[2], "element count"), {}, r.line()};
      if (e.count < 0) r.fail("element count " + str(e.count) + " is negative");
      for (const auto& other : h.elements)
        if (other.name == e.name) r.fail("a second element " + quote(e.name));
      if (e.name == "vertex" || e.name == "face") {
        if (e.count > INT_MAX) r.fail(e.name + " count " + str(e.count) + " is out of range");
        if (e.name == "vertex") h.num_vertices = static_cast<int>(e.count);
      }
      h.elements.push_back(std::move(e));
    } else if (key == "property") {
      if (h.elements.empty()) r.fail("'property' before any 'element'");
      PlyElement& e = h.elements.back();
      PlyProperty p;
      if (tok.size() == 5 && tok[1] == "list") {
        p.count_type = scalar_type(r, tok[2]);
        if (!kScalarTypes[p.count_type].integer)
          r.fail("list length type " + quote(tok[2]) + " is not an integer type");
        p.type = scalar_type(r, tok[3]);
        p.name = str(tok[4]);
      } else if (tok.size() == 3 && tok[1] != "list") {
        p.type = scalar_type(r, tok[1]);
        p.name = str(tok[2]);
      } else {
        r.fail("expected 'property <type> <name>' or 'property list <length type> <type> <name>'");
      }
      for (const auto& other : e.properties)
        if (other.name == p.name)
          r.fail("a second property " + quote(p.name) + " in " + quote(e.name));
      const bool list = p.count_type >= 0;
      if (e.name == "vertex" && (p.name == "x" || p.name == "y" || p.name == "z")) {
        if (list) r.fail("vertex coordinate " + quote(p.name) + " must be a scalar, not a list");
        p.role = p.name == "x" ? Role::x : p.name == "y" ? Role::y : Role::z;
      } else if (e.name == "face" && (p.name == "vertex_indices" || p.name == "vertex_index")) {
        if (!list || !kScalarTypes[p.type].integer)
          r.fail(quote(p.name) + " must be a list of an integer type");
        for (const auto& other : e.properties)
          if (other.role == Role::indices) r.fail("face has both vertex_indices and vertex_index");
        p.role = Role::indices;
      }
      e.properties.push_back(std::move(p));
    } else {
      r.fail("unexpected header line starting with " + quote(key));
    }
  }
  if (!have_format) r.fail("the header has no 'format' line");
  auto has = [&](const char* element, Role role) {
    for (const auto& e : h.elements)
      if (e.name == element)
        for (const auto& p : e.properties)
          if (p.role == role) return true;
    return false;
  };
  if (!has("vertex", Role::x) || !has("vertex", Role::y) || !has("vertex", Role::z))
    r.fail("the header declares no 'vertex' element with properties x, y and z");
  if (!has("face", Role::indices))
    r.fail("the header declares no 'face' element with a 'vertex_indices' list");
  return h;
}

// Values of an ascii PLY body: one element per line, checked for too few or too many values.
class AsciiSource {
 public:
  explicit AsciiSource(LineReader& r) : r_(r) {}
  void begin(const PlyElement& e, long long i) {
    e_ = &e;
    i_ = i;
    if (!r_.next(tok_)) r_.fail("file ends in " + e.name + " " + str(i) + " of " + str(e.count));
    next_ = 0;
  }
  double value(int type) {
    const ScalarType& t = kScalarTypes[type];
    if (next_ == tok_.size()) fail(e_->name + " " + str(i_) + " has too few values on its line");
    const std::string_view s = tok_[next_++];
    if (t.integer) {
      long long v = 0;
      const Parsed p = parse_number(s, v);
      if (p == Parsed::invalid) fail(quote(s) + " is not an integer (" + str(t.name) + ")");
      if (p == Parsed::out_of_range || v < t.lo || v > t.hi)
        fail(quote(s) + " is out of range for " + str(t.name));
      return static_cast<double>(v);
    }
    double v = 0;
    if (parse_number(s, v) != Parsed::ok) fail(quote(s) + " is not a number");
    return v;
  }
  void end() {
    if (next_ != tok_.size())
      fail(e_->name + " " + str(i_) + " has " + str(tok_.size() - next_) +
           " more values on its line than its properties");
  }
  void finish() {
    if (r_.next(tok_)) fail("unexpected data after the last element");
  }
  [[noreturn]] void fail(const std::string& what) const { r_.fail(what); }

 private:
  LineReader& r_;
  Tokens tok_;
  size_t next_ = 0;
  const PlyElement* e_ = nullptr;
  long long i_ = 0;
};

// One value of type T stored in the file's byte order.
template <class T>
double decode(const char* p, bool swap) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, p, sizeof b);
  if (swap) std::reverse(b, b + sizeof b);
  T v;
  std::memcpy(&v, b, sizeof v);
  return static_cast<double>(v);
}

// Values of a binary PLY body; errors name the element, as there are no lines.
class BinarySource {
 public:
  BinarySource(std::string_view data, bool big_endian, const std::string& file)
      : data_(data), swap_(big_endian != (std::endian::native == std::endian::big)), file_(file) {}
  void begin(const PlyElement& e, long long i) {
    e_ = &e;
    i_ = i;
  }
  double value(int type) {
    const int size = kScalarTypes[type].size;
    if (data_.size() - pos_ < static_cast<size_t>(size))
      fail("binary data ends in " + e_->name + " " + str(i_) + " of " + str(e_->count));
    const char* p = data_.data() + pos_;
    pos_ += size;
    switch (type) {  // the order of kScalarTypes
      case 0:
        return decode<int8_t>(p, swap_);
      case 1:
        return decode<uint8_t>(p, swap_);
      case 2:
        return decode<int16_t>(p, swap_);
      case 3:
        return decode<uint16_t>(p, swap_);
      case 4:
        return decode<int32_t>(p, swap_);
      case 5:
        return decode<uint32_t>(p, swap_);
      case 6:
        return decode<float>(p, swap_);
      default:
        return decode<double>(p, swap_);
    }
  }
  void end() {}
  void finish() {
    // Left-over bytes mean the header's counts or types do not describe the data.
    if (pos_ != data_.size())
      fail(str(data_.size() - pos_) + " bytes of unexpected data after the last element");
  }
  [[noreturn]] void fail(const std::string& what) const { throw Error(file_ + ": " + what); }

 private:
  std::string_view data_;
  bool swap_;
  const std::string& file_;
  size_t pos_ = 0;
  const PlyElement* e_ = nullptr;
  long long i_ = 0;
};

// One walk over the elements for both encodings: coordinates and triangles are kept, every
// other property (normals, colours, other elements) is read and dropped.
template <class Source>
FaceList read_ply_body(Source& src, const PlyHeader& h) {
  std::vector<double> xyz;
  FaceList out;
  for (const PlyElement& e : h.elements) {
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
    for (long long i = 0; i < e.count; ++i) {
      src.begin(e, i);
      double p[3] = {0, 0, 0};
      Triangle t = {0, 0, 0};
      for (const PlyProperty& prop : e.properties) {
        if (prop.count_type < 0) {
          const double v = src.value(prop.type);
          if (prop.role == Role::skip) continue;
          if (!std::isfinite(v))
            src.fail("vertex " + str(i) + " has a non-finite " + prop.name + " coordinate");
          p[static_cast<int>(prop.role) - static_cast<int>(Role::x)] = v;  // x, y, z in order
          continue;
        }
        const double n = src.value(prop.count_type);
        if (n < 0) src.fail(e.name + " " + str(i) + " has a negative list length");
        if (prop.role == Role::indices && n != 3)
          src.fail("face " + str(i) + " has " + str(static_cast<long long>(n)) +
                   " vertices; only triangles are supported");
        for (long long k = 0; k < static_cast<long long>(n); ++k) {
          const double v = src.value(prop.type);
          if (prop.role == Role::indices)
            t[k] = checked_index(src, static_cast<long long>(v), h.num_vertices);
        }
      }
      src.end();
      if (is_vertex) xyz.insert(xyz.end(), p, p + 3);
      if (is_face) out.triangles.push_back(t);
    }
  }
  src.finish();
  out.x = to_points(xyz);
  return out;
}

}  // namespace

FaceList read_ply(const std::string& path) {
  return parse_ply(read_file(path), path);
}

FaceList parse_ply(std::string_view text, const std::string& path) {
  LineReader r(text, path, /*hash_comments=*/false);
  const PlyHeader h = read_ply_header(r);
  if (h.format == PlyFormat::ascii) {
    AsciiSource src(r);
    return read_ply_body(src, h);
  }
  BinarySource src(text.substr(r.offset()), h.format == PlyFormat::binary_big_endian, path);
  return read_ply_body(src, h);
}

FaceList read_face_list(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".off") return read_off(path);
  if (ext == ".ply") return read_ply(path);
  if (ext == ".obj") return read_obj(path);
  if (ext == ".stl") return read_stl(path);
  if (ext == ".vtk") return read_vtk(path);
  if (ext == ".vtp") return read_vtp(path);
  throw Error(path + ": unknown mesh format " + quote(ext) +
              " (expected .off, .ply, .obj, .stl, .vtk or .vtp)");
}

Surface read_surface(const std::string& path) {
  return validated_surface(read_face_list(path), path);
}

Surface validated_surface(FaceList f, const std::string& source) {
  // The file's face order, for the messages of the self-intersection check (make_surface sorts
  // the triangles).
  const std::vector<Triangle> file_order = f.triangles;
  Surface s = make_surface(std::move(f.x), std::move(f.triangles), source);
  check_self_intersections(s.x, file_order, source);
  return s;
}

// ---------------------------------------------------------------------------------------------
// Writers
namespace {

// Shortest text that reads back to the same double (or the integer itself): exact round trips
// like %.17g, but shorter, and independent of the global locale.
template <class T>
void put(std::ostream& os, T v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  os.write(buf, r.ptr - buf);
}

void put(std::ostream& os, const Eigen::Vector3d& p) {
  put(os, p[0]);
  os << ' ';
  put(os, p[1]);
  os << ' ';
  put(os, p[2]);
}

void check_finite_points(const std::string& path, const Points& x) {
  for (int v = 0; v < x.cols(); ++v)
    if (!x.col(v).allFinite())
      throw Error("cannot write " + path + ": vertex " + str(v) + " has a non-finite coordinate");
}

// Surface is a plain struct whose positions callers move: refuse to write what no reader
// would accept back.
void check_writable(const std::string& path, const Surface& s) {
  if (s.x.cols() != s.topology.num_vertices())
    throw Error("cannot write " + path + ": " + str(s.x.cols()) + " positions for " +
                str(s.topology.num_vertices()) + " vertices");
  check_finite_points(path, s.x);
}

template <class T>
void put_little_endian(std::ostream& os, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof v);
  if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof b);
  os.write(b, sizeof b);
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

void check_fields(const std::string& path, const std::vector<Field>& fields, size_t count,
                  const char* per, const std::string& builtin) {
  std::vector<std::string> names = {builtin};
  for (const Field& f : fields) {
    const std::string where = "cannot write " + path + ": field " + quote(f.name);
    if (f.name.empty()) throw Error("cannot write " + path + ": a field has an empty name");
    if (std::find(names.begin(), names.end(), f.name) != names.end())
      throw Error(where + " is given twice (or clashes with the built-in " + quote(builtin) + ")");
    names.push_back(f.name);
    if (f.components < 1) throw Error(where + " has " + str(f.components) + " components");
    if (f.values.size() != f.components * count)
      throw Error(where + " has " + str(f.values.size()) + " values, expected " +
                  str(f.components) + " x " + str(count) + " " + per);
    for (size_t i = 0; i < f.values.size(); ++i)
      if (!std::isfinite(f.values[i])) throw Error(where + " value " + str(i) + " is not finite");
  }
}

// One <DataArray>, a tuple per line. NumberOfTuples is optional in VTK; it makes the file
// self-checking.
template <class T>
void put_array(std::ostream& os, const char* type, const std::string& name, int components,
               const std::vector<T>& values) {
  const size_t tuples = values.size() / components;
  os << "        <DataArray type=\"" << type << '"';
  if (!name.empty()) os << " Name=\"" << xml_escape(name) << '"';
  os << " NumberOfComponents=\"" << components << "\" NumberOfTuples=\"" << tuples
     << "\" format=\"ascii\">\n";
  for (size_t i = 0; i < tuples; ++i) {
    os << "          ";
    for (int c = 0; c < components; ++c) {
      if (c) os << ' ';
      put(os, values[i * components + c]);
    }
    os << '\n';
  }
  os << "        </DataArray>\n";
}

// VTK cells of one kind, each a run of point indices (VTK's connectivity + offsets arrays).
struct VtkCells {
  std::vector<int64_t> connectivity, offsets;
  template <class Indices>
  void add(const Indices& points) {
    connectivity.insert(connectivity.end(), points.begin(), points.end());
    offsets.push_back(static_cast<int64_t>(connectivity.size()));
  }
  size_t size() const { return offsets.size(); }
};

// One PolyData piece: points with the built-in "degree" and the caller's fields, then the
// cells. VTK numbers cells verts first, then lines, strips and polys; the cell data (built-in
// "area_nm2" of the polys when `area` is filled, and the caller's fields) follow that order.
struct VtkPiece {
  VtkPiece(const Points& x, const std::vector<int>& degree, const std::vector<Field>& point_fields,
           const std::vector<Field>& cell_fields)
      : x(x), degree(degree), point_fields(point_fields), cell_fields(cell_fields) {}
  const Points& x;
  const std::vector<int>& degree;
  const std::vector<Field>& point_fields;
  const std::vector<Field>& cell_fields;
  VtkCells verts, lines, polys;
  std::vector<double> area;
};

void put_cells(std::ostream& os, const char* tag, const VtkCells& cells) {
  if (cells.size() == 0) return;
  os << "      <" << tag << ">\n";
  put_array(os, "Int64", "connectivity", 1, cells.connectivity);
  put_array(os, "Int64", "offsets", 1, cells.offsets);
  os << "      </" << tag << ">\n";
}

void put_piece(std::ostream& os, const VtkPiece& p) {
  const size_t nv = p.x.cols();
  const std::vector<double> points(p.x.data(), p.x.data() + 3 * nv);
  os << "<?xml version=\"1.0\"?>\n"
     << "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
     << "  <PolyData>\n"
     << "    <Piece NumberOfPoints=\"" << nv << "\" NumberOfVerts=\"" << p.verts.size()
     << "\" NumberOfLines=\"" << p.lines.size() << "\" NumberOfStrips=\"0\" NumberOfPolys=\""
     << p.polys.size() << "\">\n"
     << "      <PointData Scalars=\"degree\">\n";
  put_array(os, "Int32", "degree", 1, p.degree);
  for (const Field& f : p.point_fields) put_array(os, "Float64", f.name, f.components, f.values);
  os << "      </PointData>\n";
  if (!p.area.empty() || !p.cell_fields.empty()) {
    os << "      <CellData" << (p.area.empty() ? "" : " Scalars=\"area_nm2\"") << ">\n";
    if (!p.area.empty()) put_array(os, "Float64", "area_nm2", 1, p.area);
    for (const Field& f : p.cell_fields) put_array(os, "Float64", f.name, f.components, f.values);
    os << "      </CellData>\n";
  }
  os << "      <Points>\n";
  put_array(os, "Float64", "", 3, points);
  os << "      </Points>\n";
  put_cells(os, "Verts", p.verts);
  put_cells(os, "Lines", p.lines);
  put_cells(os, "Polys", p.polys);
  os << "    </Piece>\n  </PolyData>\n</VTKFile>\n";
}

}  // namespace

void write_off(const std::string& path, const Surface& surface) {
  check_writable(path, surface);
  write_atomically(path, [&](std::ostream& os) {
    const Topology& top = surface.topology;
    os << "OFF\n"
       << top.num_vertices() << ' ' << top.num_triangles() << ' ' << top.num_links() << '\n';
    for (int v = 0; v < top.num_vertices(); ++v) {
      put(os, Eigen::Vector3d(surface.x.col(v)));
      os << '\n';
    }
    for (const Triangle& t : top.triangles())
      os << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
  });
}

void write_ply(const std::string& path, const Surface& surface) {
  check_writable(path, surface);
  write_atomically(
      path,
      [&](std::ostream& os) {
        const Topology& top = surface.topology;
        os << "ply\nformat binary_little_endian 1.0\ncomment written by erythro\n"
           << "element vertex " << top.num_vertices()
           << "\nproperty double x\nproperty double y\nproperty double z\n"
           << "element face " << top.num_triangles()
           << "\nproperty list uchar int vertex_indices\nend_header\n";
        for (int v = 0; v < top.num_vertices(); ++v)
          for (int k = 0; k < 3; ++k) put_little_endian<double>(os, surface.x(k, v));
        for (const Triangle& t : top.triangles()) {
          put_little_endian<uint8_t>(os, 3);
          for (int v : t) put_little_endian<int32_t>(os, v);
        }
      },
      /*binary=*/true);
}

void write_obj(const std::string& path, const Surface& surface) {
  check_writable(path, surface);
  write_atomically(path, [&](std::ostream& os) {
    os << "# written by erythro: " << surface.topology.num_vertices() << " vertices, "
       << surface.topology.num_triangles() << " triangles (nm)\n";
    for (int v = 0; v < surface.topology.num_vertices(); ++v) {
      os << "v ";
      put(os, Eigen::Vector3d(surface.x.col(v)));
      os << '\n';
    }
    for (const Triangle& t : surface.topology.triangles())
      os << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';  // OBJ counts from 1
  });
}

void write_stl(const std::string& path, const Surface& surface) {
  check_writable(path, surface);
  write_atomically(path, [&](std::ostream& os) {
    os << "solid erythro\n";
    for (const Triangle& t : surface.topology.triangles()) {
      const Eigen::Vector3d a = surface.x.col(t[0]), b = surface.x.col(t[1]),
                            c = surface.x.col(t[2]);
      os << "facet normal ";
      put(os, Eigen::Vector3d((b - a).cross(c - a).normalized()));
      os << "\nouter loop\n";
      for (const Eigen::Vector3d& p : {a, b, c}) {
        os << "vertex ";
        put(os, p);
        os << '\n';
      }
      os << "endloop\nendfacet\n";
    }
    os << "endsolid erythro\n";
  });
}

void write_vtk(const std::string& path, const Surface& surface) {
  check_writable(path, surface);
  write_atomically(path, [&](std::ostream& os) {
    const Topology& top = surface.topology;
    os << "# vtk DataFile Version 4.2\nwritten by erythro (nm)\nASCII\nDATASET POLYDATA\n"
       << "POINTS " << top.num_vertices() << " double\n";
    for (int v = 0; v < top.num_vertices(); ++v) {
      put(os, Eigen::Vector3d(surface.x.col(v)));
      os << '\n';
    }
    os << "POLYGONS " << top.num_triangles() << ' ' << 4 * top.num_triangles() << '\n';
    for (const Triangle& t : top.triangles())
      os << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
  });
}

void write_surface(const std::string& path, const Surface& surface) {
  const std::string ext = lower_extension(path);
  if (ext == ".off")
    write_off(path, surface);
  else if (ext == ".ply")
    write_ply(path, surface);
  else if (ext == ".obj")
    write_obj(path, surface);
  else if (ext == ".stl")
    write_stl(path, surface);
  else if (ext == ".vtk")
    write_vtk(path, surface);
  else if (ext == ".vtp")
    write_vtp(path, surface);
  else
    throw Error(path + ": unknown mesh format " + quote(ext) +
                " (expected .off, .ply, .obj, .stl, .vtk or .vtp)");
}

void write_vtp(const std::string& path, const Surface& surface,
               const std::vector<Field>& point_fields, const std::vector<Field>& cell_fields) {
  check_writable(path, surface);
  const Topology& top = surface.topology;
  const size_t nv = top.num_vertices(), nt = top.num_triangles();
  // Validate before creating any file: a bad field must not cost the previous output.
  check_fields(path, point_fields, nv, "vertices", "degree");
  check_fields(path, cell_fields, nt, "triangles", "area_nm2");

  VtkPiece piece{surface.x, top.degree(), point_fields, cell_fields};
  for (const Triangle& t : top.triangles()) {
    const Eigen::Vector3d p0 = surface.x.col(t[0]), p1 = surface.x.col(t[1]),
                          p2 = surface.x.col(t[2]);
    piece.area.push_back(0.5 * (p1 - p0).cross(p2 - p0).norm());
    piece.polys.add(t);
  }
  write_atomically(path, [&](std::ostream& os) { put_piece(os, piece); });
}

// ---------------------------------------------------------------------------------------------
// Network outputs (declared in mesh/network_stats.hpp)

void write_links_vtp(const std::string& path, const Points& x, const std::vector<Link>& links,
                     const std::vector<Field>& point_fields) {
  const size_t nv = x.cols();
  check_finite_points(path, x);
  check_fields(path, point_fields, nv, "points", "degree");
  std::vector<int> degree(nv, 0);
  for (size_t l = 0; l < links.size(); ++l) {
    const auto [a, b] = links[l];
    if (a < 0 || static_cast<size_t>(a) >= nv || b < 0 || static_cast<size_t>(b) >= nv)
      throw Error("cannot write " + path + ": link " + str(l) + " (" + str(a) + ", " + str(b) +
                  ") has a vertex index out of range (there are " + str(nv) + " points)");
    if (a == b)
      throw Error("cannot write " + path + ": link " + str(l) + " joins a point to itself");
    ++degree[a];
    ++degree[b];
  }
  const std::vector<Field> no_cell_fields;
  VtkPiece piece{x, degree, point_fields, no_cell_fields};
  for (size_t v = 0; v < nv; ++v) piece.verts.add(std::array<int, 1>{static_cast<int>(v)});
  for (const Link& l : links) piece.lines.add(l);
  write_atomically(path, [&](std::ostream& os) { put_piece(os, piece); });
}

void write_vertices_csv(const std::string& path, const Points& x,
                        const std::vector<std::pair<std::string, std::vector<int>>>& int_columns) {
  const size_t nv = x.cols();
  check_finite_points(path, x);
  std::vector<std::string> names = {"x_nm", "y_nm", "z_nm"};
  for (const auto& [name, values] : int_columns) {
    const std::string where = "cannot write " + path + ": column " + quote(name);
    if (name.empty()) throw Error("cannot write " + path + ": a column has an empty name");
    if (name.find_first_of(",\"\n\r") != std::string::npos || name.front() == ' ' ||
        name.back() == ' ')
      throw Error(where + " is not a plain CSV cell (no comma, quote, line end or edge space)");
    if (std::find(names.begin(), names.end(), name) != names.end())
      throw Error(where + " is given twice (or clashes with a coordinate column)");
    names.push_back(name);
    if (values.size() != nv)
      throw Error(where + " has " + str(values.size()) + " values, expected " + str(nv) +
                  " (one per point)");
  }
  write_atomically(path, [&](std::ostream& os) {
    for (size_t c = 0; c < names.size(); ++c) os << (c ? "," : "") << names[c];
    os << '\n';
    for (size_t v = 0; v < nv; ++v) {
      for (int k = 0; k < 3; ++k) {
        if (k) os << ',';
        put(os, x(k, v));
      }
      for (const auto& column : int_columns) {
        os << ',';
        put(os, column.second[v]);
      }
      os << '\n';
    }
  });
}

}  // namespace erythro::mesh
