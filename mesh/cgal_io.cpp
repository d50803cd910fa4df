// OBJ and STL, read by CGAL's readers (CGAL/IO/OBJ.h, CGAL/IO/STL.h) into a polygon soup and then
// checked here: CGAL says only whether it succeeded, so this file adds the line where its reader
// stopped (from the stream position), and the checks it does not make (triangles only, every
// index in range, finite coordinates). The topology is then validated like any other file's
// (validated_surface). Kept apart from io.cpp because CGAL is slow to compile.
#include <CGAL/IO/OBJ.h>
#include <CGAL/IO/STL.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>

#include "mesh/io.hpp"
#include "mesh/io_text.hpp"

namespace erythro::mesh {
namespace {

using detail::line_at;
using detail::quote;
using detail::str;

// A vertex as CGAL's OBJ reader reads it (`line_stream >> point`): here three complete, finite
// numbers, stricter than operator>> of double, which takes "1.5abc" as 1.5 and "nan" on some
// platforms. Whatever follows the third (a w coordinate, vertex colours) is ignored, as CGAL does.
struct ObjPoint {
  std::array<double, 3> x{};
};
std::istream& operator>>(std::istream& is, ObjPoint& p) {
  for (double& v : p.x) {
    std::string token;
    if (!(is >> token) || detail::parse_number(token, v) != detail::Parsed::ok ||
        !std::isfinite(v)) {
      is.setstate(std::ios::failbit);
      break;
    }
  }
  return is;
}

using Polygons = std::vector<std::vector<std::size_t>>;

// The text of the line that holds byte `pos`, shortened for a message.
std::string line_text(std::string_view text, size_t pos) {
  pos = std::min(pos, text.size());
  const size_t b = text.rfind('\n', pos == 0 ? 0 : pos - 1);
  const size_t begin = b == std::string_view::npos || b >= pos ? 0 : b + 1;
  const size_t end = std::min(text.find('\n', begin), text.size());
  std::string line(text.substr(begin, end - begin));
  while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
  return line;
}

// Where the stream's reading position is (CGAL leaves the stream itself in a failed state).
size_t position(std::istringstream& is) {
  const auto pos = is.rdbuf()->pubseekoff(0, std::ios::cur, std::ios::in);
  return pos < 0 ? 0 : static_cast<size_t>(pos);
}

// The line of each statement that starts with `keyword` ("f" in OBJ), in order: the n-th
// polygon CGAL returns came from the n-th of them.
std::vector<int> statement_lines(std::string_view text, std::string_view keyword) {
  std::vector<int> lines;
  int line = 1;
  for (size_t pos = 0; pos < text.size(); ++line) {
    const size_t end = std::min(text.find('\n', pos), text.size());
    const std::string_view l = text.substr(pos, end - pos);
    const size_t b = l.find_first_not_of(" \t\r");
    if (b != std::string_view::npos && l.substr(b, keyword.size()) == keyword &&
        (b + keyword.size() == l.size() ||
         std::isspace(static_cast<unsigned char>(l[b + keyword.size()]))))
      lines.push_back(line);
    pos = end + 1;
  }
  return lines;
}

// Triangles only, every index below the vertex count (CGAL's OBJ check lets index n + 1 of n
// vertices through, and a negative index beyond the first vertex wraps around).
std::vector<Triangle> checked_triangles(const Polygons& polygons, size_t num_vertices,
                                        const std::string& source,
                                        const std::vector<int>& face_lines) {
  std::vector<Triangle> triangles;
  triangles.reserve(polygons.size());
  for (size_t f = 0; f < polygons.size(); ++f) {
    std::string at = source;
    if (f < face_lines.size()) at.append(":").append(str(face_lines[f]));
    at.append(": face ").append(str(f));
    if (polygons[f].size() != 3)
      throw Error(at + " has " + str(polygons[f].size()) +
                  " vertices; only triangles are supported");
    Triangle t;
    for (int k = 0; k < 3; ++k) {
      if (polygons[f][k] >= num_vertices)
        throw Error(at + " has a vertex index out of range (there are " + str(num_vertices) +
                    " vertices, numbered from 1; a negative index counts back from the last "
                    "vertex before the face)");
      t[k] = static_cast<int>(polygons[f][k]);
    }
    triangles.push_back(t);
  }
  return triangles;
}

template <class P>
FaceList face_list(const std::vector<P>& points, std::vector<Triangle> triangles) {
  FaceList out;
  out.x.resize(3, static_cast<Eigen::Index>(points.size()));
  for (size_t v = 0; v < points.size(); ++v)
    for (int k = 0; k < 3; ++k) out.x(k, static_cast<Eigen::Index>(v)) = points[v][k];
  out.triangles = std::move(triangles);
  return out;
}

}  // namespace

FaceList read_obj(const std::string& path) {
  return parse_obj(detail::read_file(path), path);
}

FaceList parse_obj(std::string_view text, const std::string& source) {
  // A comment line after the text: a failure on the file's last line then leaves the stream
  // before it, and only CGAL's checks after the last line leave it at the end.
  // Tabs as spaces: CGAL skips from one face index to the next by looking for a space.
  std::string padded_text = std::string(text) + "\n#\n";
  std::replace(padded_text.begin(), padded_text.end(), '\t', ' ');
  std::istringstream is(std::move(padded_text));
  const size_t padded = text.size() + 3;
  std::vector<ObjPoint> obj_points;
  Polygons polygons;
  const bool ok = CGAL::IO::read_OBJ(is, obj_points, polygons);
  const size_t pos = position(is);
  if (!ok && pos > 0 && pos < padded) {
    // CGAL's reader stopped on the line it had just read, the one ending at pos - 1.
    const std::string line = line_text(text, pos - 1);
    const bool vertex = line.rfind("v ", 0) == 0 || line.rfind("v\t", 0) == 0 || line == "v";
    throw Error(source + ":" + str(line_at(text, pos - 1)) + ": CGAL's OBJ reader cannot read " +
                quote(line) +
                (vertex ? ": a vertex needs 3 finite coordinates"
                        : ": not an OBJ statement it knows (v, vt, vn, f, o, g, s, usemtl, "
                          "mtllib, # and the free-form ones)"));
  }
  std::vector<std::array<double, 3>> points;
  for (const ObjPoint& p : obj_points) points.push_back(p.x);
  if (points.empty()) throw Error(source + ": no vertices ('v' lines): not an OBJ mesh");
  if (polygons.empty()) throw Error(source + ": no faces ('f' lines): not an OBJ mesh");
  std::vector<Triangle> triangles =
      checked_triangles(polygons, points.size(), source, statement_lines(text, "f"));
  if (!ok) throw Error(source + ": CGAL's OBJ reader failed");  // not seen: the checks above
  return face_list(points, std::move(triangles));
}

// ---------------------------------------------------------------------------------------------
// STL: binary (an 80-byte header, the triangle count N as uint32, then N records of 50 bytes:
// normal, three vertices as float32 little-endian, 2 attribute bytes) or ASCII ("solid" ...
// "endsolid"). STL stores each triangle's own three vertices; CGAL's reader merges the
// coincident ones (exactly equal coordinates), which gives the network its shared vertices.

FaceList read_stl(const std::string& path) {
  return parse_stl(detail::read_file(path), path);
}

namespace {

// STL's binary numbers are little-endian.
uint32_t little_endian(uint32_t v) {
  if constexpr (std::endian::native == std::endian::big)
    v = (v >> 24) | ((v >> 8) & 0xff00u) | ((v << 8) & 0xff0000u) | (v << 24);
  return v;
}

uint32_t binary_stl_count(std::string_view text) {
  uint32_t n = 0;
  std::memcpy(&n, text.data() + 80, sizeof n);
  return little_endian(n);
}

// Non-finite floats would break the ordering of CGAL's vertex map (NaN compares equal to
// everything there) before any check could see them: refused first.
void check_binary_stl_floats(std::string_view text, uint32_t n, const std::string& source) {
  for (uint32_t t = 0; t < n; ++t)
    for (int k = 3; k < 12; ++k) {
      uint32_t bits;
      std::memcpy(&bits, text.data() + 84 + 50 * size_t{t} + 4 * k, sizeof bits);
      if (!std::isfinite(std::bit_cast<float>(little_endian(bits))))
        throw Error(source + ": triangle " + str(t) + " has a non-finite coordinate");
    }
}

bool starts_with_solid(std::string_view text) {
  const size_t b = text.find_first_not_of(" \t\r\n");
  return b != std::string_view::npos && text.substr(b, 5) == "solid" &&
         (b + 5 == text.size() || std::isspace(static_cast<unsigned char>(text[b + 5])));
}

}  // namespace

FaceList parse_stl(std::string_view text, const std::string& source) {
  using Point = std::array<double, 3>;
  std::vector<Point> points;
  std::vector<std::array<std::size_t, 3>> facets;
  std::istringstream is{std::string(text)};
  // Binary when the size matches the count, whatever the header says: many binary files start
  // their header with "solid" too. CGAL's own read_STL guesses the same way but retries the
  // other format after a failure, which would lose where the file went wrong; so its two
  // parsers are called directly.
  const bool binary = text.size() >= 84 && text.size() == 84 + 50 * size_t{binary_stl_count(text)};
  if (binary) {
    check_binary_stl_floats(text, binary_stl_count(text), source);
    if (!CGAL::IO::internal::parse_binary_STL(is, points, facets))
      throw Error(source + ": CGAL's binary STL reader failed");
  } else if (starts_with_solid(text)) {
    if (!CGAL::IO::internal::parse_ASCII_STL(is, points, facets)) {
      const size_t pos = position(is);
      if (pos >= text.size())
        throw Error(source +
                    ": the ASCII STL ends inside a facet or before 'endsolid' (CGAL's reader)");
      throw Error(source + ":" + str(line_at(text, pos)) + ": CGAL's ASCII STL reader stopped at " +
                  quote(line_text(text, pos)) +
                  ": each facet needs exactly three 'vertex x y z' lines of finite numbers, then "
                  "'endfacet'");
    }
  } else {
    throw Error(source + ": neither ASCII STL (which starts with 'solid') nor binary STL (" +
                (text.size() >= 84 ? "84 + 50 x " + str(binary_stl_count(text)) +
                                         " bytes for the triangle count in its header; the "
                                         "file has " +
                                         str(text.size())
                                   : "at least 84 bytes; the file has " + str(text.size())) +
                ")");
  }
  if (facets.empty()) throw Error(source + ": no triangles: not an STL mesh");
  for (const Point& p : points)
    if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])))
      throw Error(source + ": a vertex has a non-finite coordinate");
  std::vector<Triangle> triangles;
  triangles.reserve(facets.size());
  for (const auto& f : facets)
    triangles.push_back({static_cast<int>(f[0]), static_cast<int>(f[1]), static_cast<int>(f[2])});
  return face_list(points, std::move(triangles));
}

}  // namespace erythro::mesh
