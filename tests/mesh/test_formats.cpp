// The readers of meshes from other tools: OBJ and STL (CGAL's readers, then erythro's checks),
// legacy VTK and VTP polydata as ParaView and erythro write them. Exact round trips through
// erythro's writers, hand-written files in each encoding, and one test per kind of bad input,
// each checking that the message names the file and, for text, the line.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "mesh/io.hpp"
#include "meshes.hpp"

namespace erythro::mesh {
namespace {

namespace fs = std::filesystem;
using testing::error_of;
using ::testing::HasSubstr;
using ::testing::StartsWith;

class MeshFormats : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("erythro_formats_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& content) const {
    std::ofstream(path(name), std::ios::binary) << content;
    return path(name);
  }
  fs::path dir_;
};

Surface awkward_surface() {
  const FaceList m = testing::awkward_octahedron();
  return make_surface(m.x, m.triangles, "awkward");
}

// Bitwise, not just ==: -0.0 and 0.0 would compare equal.
void expect_same(const FaceList& read, const Surface& s) {
  ASSERT_EQ(read.x.cols(), s.x.cols());
  EXPECT_EQ(std::memcmp(read.x.data(), s.x.data(), sizeof(double) * s.x.size()), 0)
      << read.x << "\nvs\n"
      << s.x;
  EXPECT_EQ(read.triangles, s.topology.triangles());
}

// Each triangle as its three corner points, rotated so the smallest corner leads (the
// orientation kept), sorted: equal for the same surface whatever the vertex numbering.
std::vector<std::array<double, 9>> corners(const Points& x, const std::vector<Triangle>& tris) {
  std::vector<std::array<double, 9>> out;
  for (const Triangle& t : tris) {
    std::array<std::array<double, 3>, 3> p;
    for (int k = 0; k < 3; ++k) p[k] = {x(0, t[k]), x(1, t[k]), x(2, t[k])};
    const int lead = static_cast<int>(std::min_element(p.begin(), p.end()) - p.begin());
    std::array<double, 9> c;
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) c[3 * k + d] = p[(lead + k) % 3][d];
    out.push_back(c);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// ---- OBJ ----------------------------------------------------------------------------------

TEST_F(MeshFormats, ObjRoundTripIsExact) {
  const Surface s = awkward_surface();
  write_obj(path("a.obj"), s);
  expect_same(read_obj(path("a.obj")), s);
  EXPECT_EQ(read_surface(path("a.obj")).topology.num_links(), 12);
}

// What exporters write: comments, objects and groups, materials, normals and texture
// coordinates, f with v/vt/vn, v//vn and negative (relative) indices, a w coordinate, tabs and
// Windows line ends. The octahedron's six vertices are 0..5 in order.
TEST_F(MeshFormats, ReadsObjAsExportersWriteIt) {
  const FaceList oct = testing::octahedron();
  std::string text = "# exported\r\nmtllib cell.mtl\r\no cell\r\ng membrane\r\nusemtl red\r\n";
  for (int v = 0; v < 6; ++v) {
    char line[128];
    std::snprintf(line, sizeof line, "v\t%g %g %g 1.0\r\nvn 0 0 1\r\nvt 0.5 0.5\r\n", oct.x(0, v),
                  oct.x(1, v), oct.x(2, v));
    text += line;
  }
  text += "s off\r\n";
  for (size_t f = 0; f < oct.triangles.size(); ++f) {
    const Triangle& t = oct.triangles[f];
    char line[128];
    if (f % 3 == 0)
      std::snprintf(line, sizeof line, "f %d/%d/%d %d/%d/%d %d/%d/%d\r\n", t[0] + 1, t[0] + 1,
                    t[0] + 1, t[1] + 1, t[1] + 1, t[1] + 1, t[2] + 1, t[2] + 1, t[2] + 1);
    else if (f % 3 == 1)
      std::snprintf(line, sizeof line, "f %d//%d\t%d//%d %d//%d\r\n", t[0] + 1, t[0] + 1, t[1] + 1,
                    t[1] + 1, t[2] + 1, t[2] + 1);
    else
      std::snprintf(line, sizeof line, "f %d %d %d\r\n", t[0] - 6, t[1] - 6, t[2] - 6);
    text += line;
  }
  const FaceList m = read_obj(write("e.obj", text));
  EXPECT_EQ(m.x, oct.x);
  EXPECT_EQ(m.triangles, oct.triangles);
}

const char* kOctahedronObj =
    "v 1 0 0\nv -1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 0 0 -1\n"
    "f 1 3 5\nf 2 5 3\nf 1 5 4\nf 2 4 5\nf 1 6 3\nf 2 3 6\nf 1 4 6\nf 2 6 4\n";

std::string replace_line(std::string text, int line, const std::string& by) {
  std::istringstream in(text);
  std::string out, l;
  for (int n = 1; std::getline(in, l); ++n) out += (n == line ? by : l) + "\n";
  return out;
}

TEST_F(MeshFormats, ObjBadInputNamesFileAndLine) {
  ASSERT_EQ(read_obj(write("ok.obj", kOctahedronObj)).triangles, testing::octahedron().triangles);
  const std::string a = write("a.obj", replace_line(kOctahedronObj, 3, "v 0 1 x"));
  EXPECT_EQ(error_of([&] { read_obj(a); }),
            a + ":3: CGAL's OBJ reader cannot read 'v 0 1 x': a vertex needs 3 finite coordinates");
  const std::string b = write("b.obj", replace_line(kOctahedronObj, 2, "v -1 0 nan"));
  EXPECT_THAT(error_of([&] { read_obj(b); }), StartsWith(b + ":2: CGAL's OBJ reader cannot read"));
  const std::string c = write("c.obj", replace_line(kOctahedronObj, 9, "curve 1 2"));
  EXPECT_THAT(
      error_of([&] { read_obj(c); }),
      StartsWith(c + ":9: CGAL's OBJ reader cannot read 'curve 1 2': not an OBJ statement"));
  // The last line too (the reader's position is past it).
  const std::string d = write("d.obj", std::string(kOctahedronObj) + "v 1 2");
  EXPECT_THAT(error_of([&] { read_obj(d); }), StartsWith(d + ":15: CGAL's OBJ reader cannot read"));
  const std::string e = write("e.obj", replace_line(kOctahedronObj, 10, "f 1 2 3 4"));
  EXPECT_EQ(error_of([&] { read_obj(e); }),
            e + ":10: face 3 has 4 vertices; only triangles are supported");
  // CGAL lets index n + 1 of n vertices through.
  const std::string f = write("f.obj", replace_line(kOctahedronObj, 14, "f 2 6 7"));
  EXPECT_THAT(error_of([&] { read_obj(f); }),
              StartsWith(f + ":14: face 7 has a vertex index out of range (there are 6 vertices"));
  const std::string g = write("g.obj", replace_line(kOctahedronObj, 8, "f 1 3 -7"));
  EXPECT_THAT(error_of([&] { read_obj(g); }), StartsWith(g + ":8: face 1 has a vertex index out"));
  const std::string h = write("h.obj", "# nothing\nv 0 0 0\n");
  EXPECT_EQ(error_of([&] { read_obj(h); }), h + ": no faces ('f' lines): not an OBJ mesh");
}

// A file of binary garbage: the message quotes a short excerpt with the bytes outside printable
// ASCII escaped, never the raw bytes (they would garble the terminal).
TEST_F(MeshFormats, BinaryGarbageIsQuotedShortAndEscaped) {
  std::string bytes;
  for (int i = 0; i < 400; ++i) bytes += static_cast<char>((i * 37 + 11) % 256);
  bytes[0] = 'Q';  // not a known OBJ statement
  for (const char* name : {"g.obj", "g.off", "g.ply", "g.vtk", "g.stl"}) {
    const std::string file = write(name, bytes);
    const std::string e = error_of([&] { read_face_list(file); });
    EXPECT_THAT(e, StartsWith(file)) << name;
    EXPECT_LT(e.size(), file.size() + 260) << name << ": " << e;
    for (const char c : e)
      EXPECT_TRUE(c >= 0x20 && c < 0x7f) << name << ": byte " << int(c) << " in the message " << e;
  }
  const std::string obj = error_of([&] { read_face_list(write("h.obj", bytes)); });
  EXPECT_THAT(obj, HasSubstr("cannot read 'Q"));
  EXPECT_THAT(obj, HasSubstr("\\x"));
  EXPECT_THAT(obj, HasSubstr("...'"));
}

// ---- STL ----------------------------------------------------------------------------------

TEST_F(MeshFormats, StlAsciiRoundTripIsExactAndMergesTheCorners) {
  const Surface s = awkward_surface();
  write_stl(path("a.stl"), s);
  const FaceList m = read_stl(path("a.stl"));
  EXPECT_EQ(m.x.cols(), 6);  // 24 corners, 6 vertices
  EXPECT_EQ(corners(m.x, m.triangles), corners(s.x, s.topology.triangles()));
  EXPECT_EQ(read_surface(path("a.stl")).topology.num_links(), 12);
}

// Binary STL: an 80-byte header, the count, then normal, three corners (float32) and two
// attribute bytes per triangle, little-endian.
std::string binary_stl(const FaceList& m, const std::string& header) {
  std::string s = header;
  s.resize(80, ' ');
  auto put32 = [&](uint32_t v) {
    for (int b = 0; b < 4; ++b) s += static_cast<char>((v >> (8 * b)) & 0xff);
  };
  put32(static_cast<uint32_t>(m.triangles.size()));
  for (const Triangle& t : m.triangles) {
    for (int k = 0; k < 3; ++k) put32(0);
    for (int c : t)
      for (int k = 0; k < 3; ++k) put32(std::bit_cast<uint32_t>(static_cast<float>(m.x(k, c))));
    s += std::string(2, '\0');
  }
  return s;
}

TEST_F(MeshFormats, ReadsBinaryStlEvenWhenItsHeaderSaysSolid) {
  const FaceList oct = testing::octahedron();
  for (const char* header : {"binary from a CAD tool", "solid exported by SolidWorks"}) {
    const FaceList m = read_stl(write("b.stl", binary_stl(oct, header)));
    EXPECT_EQ(m.x.cols(), 6) << header;
    EXPECT_EQ(corners(m.x, m.triangles), corners(oct.x, oct.triangles)) << header;
    EXPECT_NO_THROW(validated_surface(m, "b.stl")) << header;
  }
}

TEST_F(MeshFormats, StlBadInputNamesFileAndLine) {
  std::ostringstream os;
  const Surface s = make_surface(testing::octahedron().x, testing::octahedron().triangles);
  write_stl(path("ok.stl"), s);
  std::string ok;
  {
    std::ifstream in(path("ok.stl"));
    std::ostringstream t;
    t << in.rdbuf();
    ok = t.str();
  }
  // Line 5 is the first facet's second corner.
  ASSERT_THAT(replace_line(ok, 5, "X"), HasSubstr("\nX\n"));
  const std::string a = write("a.stl", replace_line(ok, 5, "vertex 0 1 abc"));
  EXPECT_THAT(error_of([&] { read_stl(a); }),
              StartsWith(a + ":5: CGAL's ASCII STL reader stopped at 'vertex 0 1 abc'"));
  const std::string b = write("b.stl", replace_line(ok, 6, "vertex 0 1 0\nvertex 0 0 1"));
  EXPECT_THAT(error_of([&] { read_stl(b); }), StartsWith(b + ":7: CGAL's ASCII STL reader"));
  const std::string c = write("c.stl", ok.substr(0, ok.size() / 2));
  EXPECT_THAT(error_of([&] { read_stl(c); }),
              HasSubstr("ends inside a facet or before 'endsolid'"));
  const std::string bin = binary_stl(testing::octahedron(), "x");
  const std::string d = write("d.stl", bin.substr(0, bin.size() - 10));
  EXPECT_EQ(error_of([&] { read_stl(d); }),
            d + ": neither ASCII STL (which starts with 'solid') nor binary STL (84 + 50 x 8 bytes "
                "for the triangle count in its header; the file has 474)");
  std::string nan = bin;
  const float q = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&nan[84 + 50 * 2 + 12 + 4], &q, 4);
  const std::string e = write("e.stl", nan);
  EXPECT_EQ(error_of([&] { read_stl(e); }), e + ": triangle 2 has a non-finite coordinate");
  const std::string f = write("f.stl", "solid empty\nendsolid empty\n");
  EXPECT_EQ(error_of([&] { read_stl(f); }), f + ": no triangles: not an STL mesh");
  // A facet missing: the corners still merge, and the surface is open.
  FaceList open = testing::octahedron();
  open.triangles.pop_back();
  const std::string g = write("g.stl", binary_stl(open, "open"));
  EXPECT_THAT(error_of([&] { read_surface(g); }), HasSubstr("the surface is open"));
}

// ---- legacy VTK -----------------------------------------------------------------------------

TEST_F(MeshFormats, LegacyVtkRoundTripIsExact) {
  const Surface s = awkward_surface();
  write_vtk(path("a.vtk"), s);
  expect_same(read_vtk(path("a.vtk")), s);
  write_vtk(path("b.VTK"), s);  // the extension in any case
  EXPECT_EQ(read_surface(path("b.VTK")).topology.num_links(), 12);
}

const char* kOctahedronPoints = "1 0 0 -1 0 0\n0 1 0 0 -1 0\n0 0 1 0 0 -1\n";

// As ParaView 5.10 writes it (DataFile 5.1: OFFSETS and CONNECTIVITY, METADATA blocks), in
// ASCII, with field data, empty vertex and line blocks and point data to skip.
std::string paraview_vtk51_ascii() {
  std::string t =
      "# vtk DataFile Version 5.1\nvtk output\nASCII\nDATASET POLYDATA\n"
      "FIELD FieldData 1\nTimeValue 1 1 double\n0 \nPOINTS 6 float\n";
  t += kOctahedronPoints;
  t += "\nMETADATA\nINFORMATION 2\nNAME L2_NORM_RANGE LOCATION vtkDataArray\nDATA 2 1 1 \n"
       "NAME L2_NORM_FINITE_RANGE LOCATION vtkDataArray\nDATA 2 1 1 \n\n"
       "VERTICES 1 0\nOFFSETS vtktypeint64\n0 \nCONNECTIVITY vtktypeint64\n\n"
       "POLYGONS 9 24\nOFFSETS vtktypeint64\n0 3 6 9 12 15 18 21 \n24 \n"
       "CONNECTIVITY vtktypeint64\n";
  for (const Triangle& tr : testing::octahedron().triangles)
    t += std::to_string(tr[0]) + " " + std::to_string(tr[1]) + " " + std::to_string(tr[2]) + " ";
  t += "\nPOINT_DATA 6\nSCALARS degree int 1\nLOOKUP_TABLE default\n4 4 4 4 4 4\n";
  return t;
}

template <class T>
void put_big_endian(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof v);
  if constexpr (std::endian::native == std::endian::little) std::reverse(b, b + sizeof b);
  s.append(b, sizeof b);
}

// The same in BINARY (big-endian blocks, each followed by a line end), with 4.2's cell layout.
std::string vtk42_binary() {
  const FaceList oct = testing::octahedron();
  std::string t = "# vtk DataFile Version 4.2\n\nBINARY\nDATASET POLYDATA\nPOINTS 6 double\n";
  for (int v = 0; v < 6; ++v)
    for (int k = 0; k < 3; ++k) put_big_endian<double>(t, oct.x(k, v));
  t += "\nPOLYGONS 8 32\n";
  for (const Triangle& tr : oct.triangles) {
    put_big_endian<int32_t>(t, 3);
    for (int v : tr) put_big_endian<int32_t>(t, v);
  }
  t += "\nCELL_DATA 8\nSCALARS area double 1\nLOOKUP_TABLE default\n";
  for (int c = 0; c < 8; ++c) put_big_endian<double>(t, 0.5);
  return t + "\n";
}

TEST_F(MeshFormats, ReadsLegacyVtkAsParaViewWritesIt) {
  const FaceList oct = testing::octahedron();
  for (const auto& [name, text] :
       {std::pair{"a.vtk", paraview_vtk51_ascii()}, std::pair{"b.vtk", vtk42_binary()}}) {
    const FaceList m = read_vtk(write(name, text));
    EXPECT_EQ(m.x, oct.x) << name;
    EXPECT_EQ(m.triangles, oct.triangles) << name;
  }
}

TEST_F(MeshFormats, LegacyVtkBadInputNamesFileAndLine) {
  const std::string good = paraview_vtk51_ascii();
  auto line_replaced = [&](int line, const std::string& by) {
    return replace_line(good, line, by);
  };
  const std::string a = write("a.vtk", line_replaced(1, "# vtk file"));
  EXPECT_THAT(error_of([&] { read_vtk(a); }), StartsWith(a + ":1: not a legacy VTK file"));
  const std::string b = write("b.vtk", line_replaced(4, "DATASET UNSTRUCTURED_GRID"));
  EXPECT_THAT(error_of([&] { read_vtk(b); }),
              StartsWith(b + ":4: only POLYDATA is read, not UNSTRUCTURED_GRID"));
  const std::string c = write("c.vtk", line_replaced(10, "0 1 0 0 -1 zero"));
  EXPECT_EQ(error_of([&] { read_vtk(c); }), c + ":10: 'zero' is not a number (POINTS)");
  const std::string d = write("d.vtk", line_replaced(11, "0 0 1"));
  EXPECT_EQ(error_of([&] { read_vtk(d); }),
            d + ":13: 'METADATA' is not a number (POINTS)");  // 15 of the 18 coordinates
  const std::string e = write("e.vtk", line_replaced(11, "0 0 1 0 0 -1 7"));
  EXPECT_EQ(error_of([&] { read_vtk(e); }), e + ":11: more values than the 18 of POINTS");
  // A quad: offsets 0 3 7 ...
  const std::string f = write("f.vtk", line_replaced(27, "0 3 7 9 12 15 18 21 "));
  EXPECT_EQ(error_of([&] { read_vtk(f); }),
            f + ":25: polygon 1 has 4 vertices; only triangles are supported");
  const std::string g = write("g.vtk", line_replaced(22, "1 "));
  EXPECT_EQ(error_of([&] { read_vtk(g); }), g + ":22: the OFFSETS of VERTICES must start at 0");
  std::string strips = vtk42_binary();
  strips.replace(strips.find("POLYGONS"), 8, "TRIANGLE_STRIPS");
  const std::string h = write("h.vtk", strips);
  EXPECT_EQ(error_of([&] { read_vtk(h); }),
            h + ":7: TRIANGLE_STRIPS cells are not read: a cell membrane is a closed surface of "
                "triangles (POLYGONS)");
  const std::string bin = vtk42_binary();
  const std::string i = write("i.vtk", bin.substr(0, bin.find("POLYGONS") - 20));
  EXPECT_EQ(error_of([&] { read_vtk(i); }),
            i + ":5: the binary data of POINTS ends before its 18 values");
  const std::string j = write("j.vtk", good.substr(0, good.find("POLYGONS")));
  EXPECT_EQ(error_of([&] { read_vtk(j); }), j + ": no POLYGONS");
}

// ---- VTP --------------------------------------------------------------------------------------

TEST_F(MeshFormats, VtpRoundTripIsExact) {
  const Surface s = awkward_surface();
  write_vtp(path("a.vtp"), s, {{"force_pN", 3, std::vector<double>(18, 0.5)}});
  expect_same(read_vtp(path("a.vtp")), s);
  EXPECT_EQ(read_surface(path("a.vtp")).topology.num_links(), 12);
}

std::string base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t v = 0;
    const size_t n = std::min<size_t>(3, bytes.size() - i);
    for (size_t k2 = 0; k2 < 3; ++k2)
      v = (v << 8) | (k2 < n ? static_cast<unsigned char>(bytes[i + k2]) : 0);
    for (size_t k2 = 0; k2 < 4; ++k2) out += k2 <= n ? k[(v >> (18 - 6 * k2)) & 63] : '=';
  }
  return out;
}

template <class T>
std::string little_endian_bytes(const std::vector<T>& v) {
  std::string s;
  for (T x : v) {
    char b[sizeof(T)];
    std::memcpy(b, &x, sizeof x);
    if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof b);
    s.append(b, sizeof b);
  }
  return s;
}

struct OctahedronArrays {
  std::string points, connectivity, offsets;  // little-endian Float32, Int64, Int64
};
OctahedronArrays octahedron_arrays() {
  const FaceList oct = testing::octahedron();
  std::vector<float> p;
  std::vector<int64_t> c, o;
  for (int v = 0; v < 6; ++v)
    for (int k = 0; k < 3; ++k) p.push_back(static_cast<float>(oct.x(k, v)));
  for (const Triangle& t : oct.triangles) {
    c.insert(c.end(), t.begin(), t.end());
    o.push_back(static_cast<int64_t>(c.size()));
  }
  return {little_endian_bytes(p), little_endian_bytes(c), little_endian_bytes(o)};
}

std::string vtp_head(const std::string& attributes) {
  return "<?xml version=\"1.0\"?>\n<!-- a comment -->\n<VTKFile type=\"PolyData\" version=\"1.0\" "
         "byte_order=\"LittleEndian\"" +
         attributes +
         ">\n  <PolyData>\n    <Piece NumberOfPoints=\"6\" NumberOfVerts=\"0\" "
         "NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"8\">\n"
         "      <PointData Normals=\"n\">\n        <DataArray type=\"Float32\" Name=\"n\" "
         "NumberOfComponents=\"3\" format=\"ascii\">nothing read here</DataArray>\n"
         "      </PointData>\n";
}

// Inline base64 ("binary"): each array's header (its byte count, here UInt32) and data encoded
// either as one run or as two (VTK has done both).
std::string vtp_inline_binary(bool separate) {
  const OctahedronArrays a = octahedron_arrays();
  auto encode = [&](const std::string& data) {
    const std::string header = little_endian_bytes(std::vector<uint32_t>{uint32_t(data.size())});
    return separate ? base64(header) + base64(data) : base64(header + data);
  };
  return vtp_head("") +
         "      <Points>\n        <DataArray type=\"Float32\" NumberOfComponents=\"3\" "
         "format=\"binary\">\n          " +
         encode(a.points) +
         "\n        </DataArray>\n      </Points>\n      <Polys>\n"
         "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"binary\">" +
         encode(a.connectivity) +
         "</DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"binary\">" +
         encode(a.offsets) +
         "</DataArray>\n      </Polys>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
}

// Appended data (ParaView's default layout), raw or base64, with UInt64 headers.
std::string vtp_appended(bool raw) {
  const OctahedronArrays a = octahedron_arrays();
  std::string data, offsets[3];
  int i = 0;
  for (const std::string* d : {&a.points, &a.connectivity, &a.offsets}) {
    offsets[i++] = std::to_string(data.size());
    const std::string block = little_endian_bytes(std::vector<uint64_t>{d->size()}) + *d;
    data += raw ? block : base64(block);
  }
  return vtp_head(" header_type=\"UInt64\"") +
         "      <Points>\n        <DataArray type=\"Float32\" NumberOfComponents=\"3\" "
         "format=\"appended\" offset=\"" +
         offsets[0] +
         "\"/>\n      </Points>\n      <Polys>\n        <DataArray type=\"Int64\" "
         "Name=\"connectivity\" format=\"appended\" offset=\"" +
         offsets[1] +
         "\"/>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"appended\" "
         "offset=\"" +
         offsets[2] +
         "\"/>\n      </Polys>\n    </Piece>\n  </PolyData>\n  <AppendedData encoding=\"" +
         (raw ? "raw" : "base64") + "\">\n   _" + data + "\n  </AppendedData>\n</VTKFile>\n";
}

TEST_F(MeshFormats, ReadsVtpInEveryUncompressedEncoding) {
  const FaceList oct = testing::octahedron();
  const std::pair<const char*, std::string> files[] = {
      {"binary_one_run.vtp", vtp_inline_binary(false)},
      {"binary_two_runs.vtp", vtp_inline_binary(true)},
      {"appended_raw.vtp", vtp_appended(true)},
      {"appended_base64.vtp", vtp_appended(false)}};
  for (const auto& [name, text] : files) {
    const FaceList m = read_vtp(write(name, text));
    EXPECT_EQ(m.x, oct.x) << name;
    EXPECT_EQ(m.triangles, oct.triangles) << name;
  }
}

TEST_F(MeshFormats, VtpBadInputNamesFileAndLine) {
  const std::string z = write(
      "z.vtp", vtp_head(" compressor=\"vtkZLibDataCompressor\"") + "</Piece></PolyData></VTKFile>");
  EXPECT_THAT(error_of([&] { read_vtp(z); }),
              StartsWith(z + ":3: compressed data (vtkZLibDataCompressor) are not supported"));
  const std::string u = write("u.vtp", "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\">\n");
  EXPECT_THAT(error_of([&] { read_vtp(u); }),
              StartsWith(u + ":2: only VTK PolyData files are read, not 'ImageData'"));
  const Surface s = make_surface(testing::octahedron().x, testing::octahedron().triangles);
  write_vtp(path("ok.vtp"), s);
  std::string ok;
  {
    std::ifstream in(path("ok.vtp"));
    std::ostringstream t;
    t << in.rdbuf();
    ok = t.str();
  }
  // erythro's own layout: the points' coordinates from line 23 on, one point per line.
  const size_t first_point = ok.find("1 0 0\n");
  ASSERT_NE(first_point, std::string::npos);
  const int line = 1 + static_cast<int>(std::count(ok.begin(), ok.begin() + first_point, '\n'));
  std::string bad = ok;
  bad.replace(first_point, 5, "1 0 x");
  const std::string a = write("a.vtp", bad);
  EXPECT_EQ(error_of([&] { read_vtp(a); }),
            a + ":" + std::to_string(line) + ": 'x' is not a number (DataArray of Points)");
  std::string short_points = ok;
  short_points.replace(first_point, 6, "");
  const std::string b = write("b.vtp", short_points);
  EXPECT_EQ(error_of([&] { read_vtp(b); }), b + ":" + std::to_string(line - 1) +
                                                ": DataArray of Points has 15 values, expected 18");
  std::string appended = vtp_appended(true);
  appended = appended.substr(0, appended.find("<AppendedData"));
  const std::string c = write("c.vtp", appended);
  EXPECT_THAT(error_of([&] { read_vtp(c); }),
              HasSubstr("is appended, but the file has no <AppendedData>"));
  std::string truncated = vtp_appended(false);
  truncated = truncated.substr(0, truncated.size() - 40);
  const std::string d = write("d.vtp", truncated);
  EXPECT_THAT(error_of([&] { read_vtp(d); }), HasSubstr("fewer than the 64 bytes its header"));
  std::string two = ok;
  two.insert(two.find("</PolyData>"), "<Piece NumberOfPoints=\"0\"></Piece>\n");
  const std::string e = write("e.vtp", two);
  EXPECT_THAT(error_of([&] { read_vtp(e); }), HasSubstr(": a second <Piece>"));
}

TEST_F(MeshFormats, ExtensionPicksTheReaderAndUnknownOnesAreNamed) {
  const Surface s = awkward_surface();
  for (const char* name : {"x.off", "x.ply", "x.obj", "x.stl", "x.vtk", "x.vtp"}) {
    write_surface(path(name), s);
    const Surface back = read_surface(path(name));
    EXPECT_EQ(corners(back.x, back.topology.triangles()), corners(s.x, s.topology.triangles()))
        << name;
  }
  const std::string p = write("x.msh", "");
  EXPECT_EQ(error_of([&] { read_surface(p); }),
            p + ": unknown mesh format '.msh' (expected .off, .ply, .obj, .stl, .vtk or .vtp)");
  // Two components and an open surface keep the validation's messages, whatever the format.
  FaceList two = testing::tetrahedron();
  FaceList other = testing::tetrahedron();
  two.x.conservativeResize(3, 8);
  two.x.rightCols(4) = other.x.array() + 5.0;
  for (Triangle t : other.triangles) two.triangles.push_back({t[0] + 4, t[1] + 4, t[2] + 4});
  std::string obj;
  for (int v = 0; v < 8; ++v)
    obj += "v " + std::to_string(two.x(0, v)) + " " + std::to_string(two.x(1, v)) + " " +
           std::to_string(two.x(2, v)) + "\n";
  for (const Triangle& t : two.triangles)
    obj += "f " + std::to_string(t[0] + 1) + " " + std::to_string(t[1] + 1) + " " +
           std::to_string(t[2] + 1) + "\n";
  const std::string q = write("two.obj", obj);
  EXPECT_THAT(error_of([&] { read_surface(q); }), HasSubstr("component"));
}

}  // namespace
}  // namespace erythro::mesh
