// Mesh files: exact round trips (OFF, binary PLY), hand-written PLY in every encoding with
// properties to skip, VTP structure, atomic writes, and one test per kind of bad input, each
// checking that its message names the file and, for text, the line.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "base/atomic_file.hpp"
#include "mesh/generators.hpp"
#include "mesh/io.hpp"
#include "meshes.hpp"

namespace erythro::mesh {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::StartsWith;

using testing::error_of;

// Each test gets its own empty directory, removed afterwards.
class MeshIo : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("erythro_io_" + std::to_string(::getpid()) + "_" +
                                        info->test_suite_name() + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& content) const {
    std::ofstream(path(name), std::ios::binary) << content;
    return path(name);
  }
  static std::string read(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  std::vector<std::string> files() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
  }

  fs::path dir_;
};

Surface awkward_surface() {
  FaceList m = testing::awkward_octahedron();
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

// The octahedron as an ascii OFF text (coordinates +-1), with comments and blank lines.
const char* kOctahedronOff =
    "# an octahedron\n"
    "OFF\n"
    "\n"
    "6 8 12  # counts\n"
    "1 0 0\n-1 0 0\n0 1 0\n0 -1 0\n0 0 1\n0 0 -1\n"
    "3 0 2 4\n3 1 4 2\n3 0 4 3\n3 1 3 4\n3 0 5 2\n3 1 2 5\n3 0 3 5\n3 1 5 3\n";

TEST_F(MeshIo, OffRoundTripIsExact) {
  const Surface s = awkward_surface();
  write_off(path("a.off"), s);
  expect_same(read_off(path("a.off")), s);
  const Surface back = read_surface(path("a.off"));
  EXPECT_EQ(back.topology.num_links(), 12);
  EXPECT_EQ(files(), std::vector<std::string>{"a.off"});  // no temporary left behind
}

TEST_F(MeshIo, PlyBinaryRoundTripIsExact) {
  const Surface s = awkward_surface();
  write_ply(path("a.ply"), s);
  EXPECT_THAT(read(path("a.ply")), StartsWith("ply\nformat binary_little_endian 1.0\n"));
  expect_same(read_ply(path("a.ply")), s);
}

TEST_F(MeshIo, ReadsHandWrittenOff) {
  const FaceList m = read_off(write("o.off", kOctahedronOff));
  const FaceList expected = testing::octahedron();
  EXPECT_EQ(m.x, expected.x);
  EXPECT_EQ(m.triangles, expected.triangles);
  // Counts on the header line, no header at all, and Windows line ends are accepted too.
  EXPECT_EQ(read_off(write("p.off",
                           "OFF 4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
                           "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"))
                .triangles,
            testing::tetrahedron().triangles);
  EXPECT_EQ(read_off(write("q.off",
                           "4 4 6\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n0 0 1\r\n"
                           "3 0 2 1\r\n3 0 1 3\r\n3 0 3 2\r\n3 1 2 3\r\n"))
                .x,
            testing::tetrahedron().x);
}

TEST_F(MeshIo, AsciiPlyWithExtraPropertiesRoundTripsExactly) {
  const Surface s = awkward_surface();
  std::string text =
      "ply\nformat ascii 1.0\ncomment made by hand\nobj_info test\n"
      "element vertex 6\nproperty double x\nproperty float nx\nproperty double y\n"
      "property double z\nproperty float ny\nproperty float nz\nproperty uchar red\n"
      "element face 8\nproperty list uchar int vertex_indices\nproperty int32 label\n"
      "element edge 2\nproperty int vertex1\nproperty list uint8 float32 weights\n"
      "end_header\n";
  char line[256];
  for (int v = 0; v < 6; ++v) {
    std::snprintf(line, sizeof line, "%.17g 0.5 %.17g %.17g -0.25 1e-3 255\n", s.x(0, v), s.x(1, v),
                  s.x(2, v));
    text += line;
  }
  for (const Triangle& t : s.topology.triangles())
    text += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) +
            " -7\n";
  text += "0 2 0.5 1.5\n2 0\n";  // an empty list too
  expect_same(read_ply(write("a.ply", text)), s);
}

// Appends v in the given byte order.
template <class T>
void put(std::string& out, T v, std::endian order) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof v);
  if (order != std::endian::native) std::reverse(b, b + sizeof b);
  out.append(b, sizeof b);
}

// The octahedron in binary PLY, with every scalar type (names and aliases) among the
// properties to skip, a float x, an int16 z and an extra element.
std::string binary_octahedron_ply(std::endian order) {
  std::string s = std::string("ply\nformat ") +
                  (order == std::endian::big ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\ncomment all the types\n"
                  "element vertex 6\n"
                  "property char a\nproperty float x\nproperty uint8 b\nproperty float64 y\n"
                  "property short c\nproperty int16 z\nproperty ushort d\nproperty int e\n"
                  "property uint32 f\nproperty double g\n"
                  "element material 1\nproperty float shininess\nproperty int8 kind\n"
                  "element face 8\nproperty uchar flags\n"
                  "property list uint16 uint vertex_indices\n"
                  "end_header\n";
  const FaceList m = testing::octahedron();
  for (int v = 0; v < 6; ++v) {
    put<int8_t>(s, -5, order);
    put<float>(s, static_cast<float>(m.x(0, v)), order);
    put<uint8_t>(s, 200, order);
    put<double>(s, m.x(1, v), order);
    put<int16_t>(s, -300, order);
    put<int16_t>(s, static_cast<int16_t>(m.x(2, v)), order);
    put<uint16_t>(s, 60000, order);
    put<int32_t>(s, -70000, order);
    put<uint32_t>(s, 4000000000u, order);
    put<double>(s, 1e300, order);
  }
  put<float>(s, 0.5f, order);
  put<int8_t>(s, 3, order);
  for (const Triangle& t : m.triangles) {
    put<uint8_t>(s, 9, order);
    put<uint16_t>(s, 3, order);
    for (int v : t) put<uint32_t>(s, static_cast<uint32_t>(v), order);
  }
  return s;
}

TEST_F(MeshIo, ReadsBigEndianBinaryPly) {
  const FaceList m = read_ply(write("big.ply", binary_octahedron_ply(std::endian::big)));
  EXPECT_EQ(m.x, testing::octahedron().x);
  EXPECT_EQ(m.triangles, testing::octahedron().triangles);
}

TEST_F(MeshIo, ReadsLittleEndianBinaryPlyWithAllTypes) {
  const FaceList m = read_ply(write("little.ply", binary_octahedron_ply(std::endian::little)));
  EXPECT_EQ(m.x, testing::octahedron().x);
  EXPECT_EQ(m.triangles, testing::octahedron().triangles);
}

// Attributes and the whitespace-separated values of each <DataArray> of a VTP file.
struct Array {
  std::map<std::string, std::string> attributes;
  std::vector<std::string> values;
};
std::vector<Array> data_arrays(const std::string& xml) {
  std::vector<Array> arrays;
  const std::regex array_re("<DataArray([^>]*)>([^<]*)</DataArray>");
  const std::regex attribute_re("(\\w+)=\"([^\"]*)\"");
  for (std::sregex_iterator it(xml.begin(), xml.end(), array_re), end; it != end; ++it) {
    Array a;
    const std::string attrs = (*it)[1], body = (*it)[2];
    for (std::sregex_iterator at(attrs.begin(), attrs.end(), attribute_re); at != end; ++at)
      a.attributes[(*at)[1]] = (*at)[2];
    std::istringstream values(body);
    for (std::string v; values >> v;) a.values.push_back(v);
    arrays.push_back(std::move(a));
  }
  return arrays;
}

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

TEST_F(MeshIo, VtpIsWellFormed) {
  const Surface s = awkward_surface();
  Field velocity{"velocity", 3, std::vector<double>(18)};
  for (int i = 0; i < 18; ++i) velocity.values[i] = i / 7.0;
  const Field tension{"tension <pN/nm>", 1, std::vector<double>(8, -2.5)};
  write_vtp(path("a.vtp"), s, {velocity}, {tension});
  const std::string xml = read(path("a.vtp"));

  EXPECT_THAT(xml, StartsWith("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" "
                              "version=\"0.1\" byte_order=\"LittleEndian\">"));
  EXPECT_THAT(xml, HasSubstr("NumberOfPoints=\"6\""));
  EXPECT_THAT(xml, HasSubstr("NumberOfPolys=\"8\""));
  for (const char* tag :
       {"VTKFile", "PolyData", "Piece", "PointData", "CellData", "Points", "Polys", "DataArray"})
    EXPECT_EQ(count(xml, std::string("<") + tag + " ") + count(xml, std::string("<") + tag + ">"),
              count(xml, std::string("</") + tag + ">"))
        << tag;

  const std::vector<Array> arrays = data_arrays(xml);
  std::map<std::string, const Array*> by_name;
  for (const Array& a : arrays) {
    const int components = std::stoi(a.attributes.at("NumberOfComponents"));
    const size_t tuples = std::stoul(a.attributes.at("NumberOfTuples"));
    EXPECT_EQ(a.values.size(), components * tuples) << a.attributes.at("type");
    EXPECT_EQ(a.attributes.at("format"), "ascii");
    by_name[a.attributes.count("Name") ? a.attributes.at("Name") : "points"] = &a;
  }
  ASSERT_EQ(arrays.size(), 7u);
  for (const char* name : {"degree", "velocity", "area_nm2", "tension &lt;pN/nm&gt;", "points",
                           "connectivity", "offsets"})
    ASSERT_TRUE(by_name.count(name)) << name;
  EXPECT_EQ(by_name["degree"]->attributes.at("type"), "Int32");
  EXPECT_EQ(by_name["degree"]->values, std::vector<std::string>(6, "4"));
  EXPECT_EQ(by_name["velocity"]->attributes.at("NumberOfTuples"), "6");
  for (int i = 0; i < 18; ++i) EXPECT_EQ(std::stod(by_name["velocity"]->values[i]), i / 7.0);
  EXPECT_EQ(by_name["area_nm2"]->attributes.at("NumberOfTuples"), "8");
  double area = 0;
  for (const auto& v : by_name["area_nm2"]->values) area += std::stod(v);
  EXPECT_NEAR(area, total_area(s.topology, s.x), 1e-9 * area);
  EXPECT_EQ(by_name["tension &lt;pN/nm&gt;"]->values, std::vector<std::string>(8, "-2.5"));
  for (int i = 0; i < 18; ++i)  // full precision: the positions read back exactly
    EXPECT_EQ(std::stod(by_name["points"]->values[i]), s.x.data()[i]);
  EXPECT_EQ(by_name["connectivity"]->values.size(), 24u);
  EXPECT_EQ(by_name["connectivity"]->values[4], std::to_string(s.topology.triangles()[1][1]));
  EXPECT_EQ(by_name["offsets"]->values.front(), "3");
  EXPECT_EQ(by_name["offsets"]->values.back(), "24");
}

TEST_F(MeshIo, VtpRejectsWrongFieldSize) {
  const Surface s = awkward_surface();
  const std::string p = path("a.vtp");
  EXPECT_THAT(error_of([&] {
                write_vtp(p, s, {{"velocity", 3, std::vector<double>(17)}});
              }),
              HasSubstr("field 'velocity' has 17 values, expected 3 x 6 vertices"));
  EXPECT_THAT(error_of([&] {
                write_vtp(p, s, {}, {{"stress", 1, std::vector<double>(6)}});
              }),
              HasSubstr("field 'stress' has 6 values, expected 1 x 8 triangles"));
  EXPECT_THAT(error_of([&] {
                write_vtp(p, s, {}, {{"area_nm2", 1, std::vector<double>(8)}});
              }),
              HasSubstr("field 'area_nm2' is given twice"));
  std::vector<double> nan_values(6, 1.0);
  nan_values[2] = std::nan("");
  EXPECT_THAT(error_of([&] {
                write_vtp(p, s, {{"h", 1, nan_values}});
              }),
              HasSubstr("field 'h' value 2 is not finite"));
  EXPECT_TRUE(files().empty());
}

TEST_F(MeshIo, WriteSurfaceChoosesByExtension) {
  const Surface s = awkward_surface();
  write_surface(path("a.OFF"), s);
  write_surface(path("b.Ply"), s);
  write_surface(path("c.vtp"), s);
  EXPECT_THAT(read(path("a.OFF")), StartsWith("OFF\n6 8 12\n"));
  EXPECT_THAT(read(path("b.Ply")), StartsWith("ply\n"));
  EXPECT_THAT(read(path("c.vtp")), StartsWith("<?xml"));
  expect_same(read_off(path("a.OFF")), s);
  EXPECT_THAT(error_of([&] { write_surface(path("d.xyz"), s); }),
              HasSubstr("unknown mesh format '.xyz' (expected .off, .ply, .obj, .stl, .vtk or "
                        ".vtp)"));
}

TEST_F(MeshIo, WritersRejectNonFinitePositions) {
  Surface s = awkward_surface();
  s.x(2, 3) = INFINITY;
  EXPECT_THAT(error_of([&] { write_off(path("a.off"), s); }),
              HasSubstr("vertex 3 has a non-finite coordinate"));
  EXPECT_TRUE(files().empty());
}

TEST_F(MeshIo, AtomicWriteReplacesTheFile) {
  const std::string p = write("out.txt", "old");
  write_atomically(p, [](std::ostream& os) { os << "new " << 1234567; });
  EXPECT_EQ(read(p), "new 1234567");
  EXPECT_EQ(files(), std::vector<std::string>{"out.txt"});
}

TEST_F(MeshIo, AtomicWriteKeepsTheOldFileWhenTheWriterThrows) {
  const std::string p = write("out.txt", "old");
  EXPECT_THROW(write_atomically(p,
                                [](std::ostream& os) {
                                  os << std::string(100000, 'x');  // past the stream buffer
                                  throw std::runtime_error("interrupted");
                                }),
               std::runtime_error);
  EXPECT_EQ(read(p), "old");
  EXPECT_EQ(files(), std::vector<std::string>{"out.txt"});
}

TEST_F(MeshIo, AtomicWriteToMissingDirectoryFails) {
  const std::string p = path("no/such/dir/out.txt");
  EXPECT_THAT(error_of([&] { write_atomically(p, [](std::ostream& os) { os << "x"; }); }),
              HasSubstr("cannot write " + p + ": cannot create " + p + ".tmp."));
  EXPECT_THAT(error_of([&] { write_atomically(p, [](std::ostream& os) { os << "x"; }); }),
              HasSubstr("No such file or directory"));
}

// ---- bad input: one test each, every message names the file (and the line for text) ----

TEST_F(MeshIo, MissingFile) {
  const std::string p = path("missing.off");
  EXPECT_THAT(error_of([&] { read_off(p); }),
              HasSubstr("cannot open " + p + ": No such file or directory"));
  EXPECT_THAT(error_of([&] { read_surface(path("missing.ply")); }), HasSubstr("cannot open"));
  EXPECT_THAT(error_of([&] { read_off(dir_.string()); }), HasSubstr("is a directory"));
}

TEST_F(MeshIo, UnknownExtension) {
  const std::string p = write("cell.xyz", kOctahedronOff);
  EXPECT_EQ(error_of([&] { read_surface(p); }),
            p + ": unknown mesh format '.xyz' (expected .off, .ply, .obj, .stl, .vtk or .vtp)");
}

TEST_F(MeshIo, TruncatedVertexList) {
  const std::string p = write("t.off", "OFF\n# comment\n6 8 12\n1 0 0\n-1 0 0\n");
  EXPECT_EQ(error_of([&] { read_off(p); }), p + ":5: file ends after 2 of 6 vertices");
}

TEST_F(MeshIo, TruncatedFaceList) {
  std::string text = kOctahedronOff;
  text.resize(text.rfind("3 0 3 5"));
  const std::string p = write("t.off", text);
  EXPECT_EQ(error_of([&] { read_off(p); }), p + ":16: file ends after 6 of 8 faces");
}

TEST_F(MeshIo, NanCoordinate) {
  const std::string p = write("t.off", "OFF\n4 4 6\n0 0 0\n1 nan 0\n0 1 0\n0 0 1\n");
  EXPECT_EQ(error_of([&] { read_off(p); }), p + ":4: coordinate 'nan' is not a finite number");
  const std::string q = write("u.off", "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 -inf\n");
  EXPECT_EQ(error_of([&] { read_off(q); }), q + ":6: coordinate '-inf' is not a finite number");
  const std::string r = write("v.off", "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1e999\n");
  EXPECT_THAT(error_of([&] { read_off(r); }), HasSubstr(":6: coordinate '1e999' is not a finite"));
}

TEST_F(MeshIo, WrongNumberOfCoordinates) {
  const std::string p = write("t.off", "OFF\n4 4 6\n0 0 0\n1 0\n");
  EXPECT_EQ(error_of([&] { read_off(p); }), p + ":4: expected 3 coordinates, found 2");
  const std::string q = write("u.off", "OFF\n4 4 6\n0 0 0 1\n");
  EXPECT_EQ(error_of([&] { read_off(q); }), q + ":3: expected 3 coordinates, found 4");
}

TEST_F(MeshIo, QuadFace) {
  const std::string p = write("t.off", "OFF\n4 1 4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  EXPECT_EQ(error_of([&] { read_off(p); }),
            p + ":7: face 0 has 4 vertices; only triangles are supported");
  const std::string q = write("q.ply",
                              "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n"
                              "property float y\nproperty float z\nelement face 1\n"
                              "property list uchar int vertex_indices\nend_header\n"
                              "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  EXPECT_EQ(error_of([&] { read_ply(q); }),
            q + ":14: face 0 has 4 vertices; only triangles are supported");
}

TEST_F(MeshIo, NonNumericToken) {
  const std::string p = write("t.off", "OFF\n4 4 6\n0 0 0\n1.5abc 0 0\n");
  EXPECT_EQ(error_of([&] { read_off(p); }), p + ":4: coordinate '1.5abc' is not a number");
  const std::string q = write("u.off", "OFF\nfour 4 6\n");
  EXPECT_EQ(error_of([&] { read_off(q); }), q + ":2: vertex count 'four' is not an integer");
  const std::string r = write("v.off", "OFF\n4 1 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1.0 2\n");
  EXPECT_EQ(error_of([&] { read_off(r); }), r + ":7: vertex index '1.0' is not an integer");
}

TEST_F(MeshIo, VertexIndexOutOfRange) {
  const std::string p = write("t.off", "OFF\n4 1 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 4 2\n");
  EXPECT_EQ(error_of([&] { read_off(p); }),
            p + ":7: vertex index 4 is out of range (there are 4 vertices, numbered from 0)");
}

TEST_F(MeshIo, TrailingData) {
  const std::string p = write("t.off", std::string(kOctahedronOff) + "3 0 1 2\n");
  EXPECT_EQ(error_of([&] { read_off(p); }),
            p + ":19: unexpected data after the last of the 8 faces");
}

TEST_F(MeshIo, UnsupportedOffVariant) {
  const std::string p = write("t.off", "COFF\n4 4 6\n");
  EXPECT_THAT(error_of([&] { read_off(p); }), HasSubstr(":1: unsupported OFF variant 'COFF'"));
}

TEST_F(MeshIo, InvalidTopologyIsReportedWithThePath) {
  std::string text = kOctahedronOff;
  text.replace(text.find("6 8 12"), 6, "6 7 12");
  text.resize(text.rfind("3 1 5 3"));
  const std::string p = write("open.off", text);
  EXPECT_THAT(error_of([&] { read_surface(p); }),
              AllOf(StartsWith(p + ": edge"), HasSubstr("the surface is open")));
}

std::string ply_header(const std::string& format_line) {
  return "ply\n" + format_line +
         "\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
         "element face 4\nproperty list uchar int vertex_indices\nend_header\n";
}

TEST_F(MeshIo, BadPlyHeader) {
  const std::string a = write("a.ply", "solid cube\n");
  EXPECT_EQ(error_of([&] { read_ply(a); }),
            a + ":1: not a PLY file (the first line must be 'ply')");
  const std::string b = write("b.ply", ply_header("format binary_middle_endian 1.0"));
  EXPECT_EQ(error_of([&] { read_ply(b); }),
            b + ":2: unknown format 'binary_middle_endian' (expected ascii, "
                "binary_little_endian or binary_big_endian)");
  const std::string c = write("c.ply", ply_header("format ascii 2.0"));
  EXPECT_EQ(error_of([&] { read_ply(c); }), c + ":2: unsupported PLY version '2.0' (expected 1.0)");
  std::string text = ply_header("format ascii 1.0");
  text.replace(text.find("float y"), 5, "float128");
  const std::string d = write("d.ply", text);
  EXPECT_EQ(error_of([&] { read_ply(d); }), d + ":5: unknown property type 'float128'");
  const std::string e = write("e.ply", "ply\nformat ascii 1.0\nelement vertex 4\n");
  EXPECT_EQ(error_of([&] { read_ply(e); }), e + ":3: the header ends without 'end_header'");
  text = ply_header("format ascii 1.0");
  text.replace(text.find("property float z\n"), 17, "");
  const std::string f = write("f.ply", text);
  EXPECT_THAT(error_of([&] { read_ply(f); }),
              HasSubstr("no 'vertex' element with properties x, y and z"));
}

// Found by review while fuzzing (fuzz/): a binary PLY with a property-less element of count
// 1e18 made the reader loop over elements that take no bytes, for ever.
TEST_F(MeshIo, PlyElementWithoutProperties) {
  for (const char* format : {"ascii", "binary_little_endian"}) {
    std::string text = ply_header(std::string("format ") + format + " 1.0");
    text.insert(text.find("element vertex"), "element junk 1000000000000000000\n");
    const std::string p = write(std::string(format) + ".ply", text);
    EXPECT_EQ(error_of([&] { read_ply(p); }), p + ":3: element 'junk' has no properties");
  }
  // Declared with no instances, it is harmless and read as before.
  std::string text = ply_header("format ascii 1.0") + "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
  text.insert(text.find("end_header"), "element nothing 0\n");
  for (const char* f : {"3 0 2 1\n", "3 0 1 3\n", "3 0 3 2\n", "3 1 2 3\n"}) text += f;
  EXPECT_EQ(read_ply(write("empty.ply", text)).triangles.size(), 4u);
}

TEST_F(MeshIo, BadAsciiPlyBody) {
  const std::string header = ply_header("format ascii 1.0");
  const std::string a = write("a.ply", header + "0 0 0\n1 0 0\n0 1\n");
  EXPECT_EQ(error_of([&] { read_ply(a); }), a + ":12: vertex 2 has too few values on its line");
  const std::string b = write("b.ply", header + "0 0 0\n1 0 0 7\n");
  EXPECT_EQ(error_of([&] { read_ply(b); }),
            b + ":11: vertex 1 has 1 more values on its line than its properties");
  const std::string c = write("c.ply", header + "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n");
  EXPECT_EQ(error_of([&] { read_ply(c); }), c + ":14: file ends in face 1 of 4");
  const std::string d = write("d.ply", header + "0 0 0\n1 0 nan\n");
  EXPECT_EQ(error_of([&] { read_ply(d); }), d + ":11: vertex 1 has a non-finite z coordinate");
  const std::string e = write("e.ply", header + "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 -1\n");
  EXPECT_THAT(error_of([&] { read_ply(e); }), HasSubstr(":14: vertex index -1 is out of range"));
  const std::string f = write("f.ply", header + "0 0 0\n1 0 x\n");
  EXPECT_EQ(error_of([&] { read_ply(f); }), f + ":11: 'x' is not a number");
}

TEST_F(MeshIo, TruncatedBinaryPly) {
  write_ply(path("full.ply"), awkward_surface());
  const std::string full = read(path("full.ply"));
  // A face is 1 + 3*4 = 13 bytes: cutting 20 bytes leaves 6 of 8 faces and part of the 7th.
  const std::string p = write("cut.ply", full.substr(0, full.size() - 20));
  EXPECT_EQ(error_of([&] { read_ply(p); }), p + ": binary data ends in face 6 of 8");
  const std::string q = write("cut2.ply", full.substr(0, full.find("end_header\n") + 11 + 100));
  EXPECT_EQ(error_of([&] { read_ply(q); }), q + ": binary data ends in vertex 4 of 6");
  const std::string r = write("long.ply", full + "x");
  EXPECT_EQ(error_of([&] { read_ply(r); }),
            r + ": 1 bytes of unexpected data after the last element");
}

TEST_F(MeshIo, BinaryPlyQuadFace) {
  std::string s = ply_header("format binary_little_endian 1.0");
  for (int i = 0; i < 12; ++i) put<float>(s, static_cast<float>(i), std::endian::little);
  put<uint8_t>(s, 4, std::endian::little);
  const std::string p = write("q.ply", s);
  EXPECT_EQ(error_of([&] { read_ply(p); }),
            p + ": face 0 has 4 vertices; only triangles are supported");
}

TEST_F(MeshIo, SelfIntersectingMesh) {
  // A level-2 icosphere with vertex 0 pushed through the centre to the far side: valid in every
  // other respect. Its faces are written in reverse order, so that the file's face numbers differ
  // from the sorted ones: the message must name the file's.
  const Surface ico = icosphere(2, 1.0);
  std::ostringstream off;
  off << "OFF\n" << ico.x.cols() << " " << ico.topology.num_triangles() << " 0\n";
  for (Eigen::Index v = 0; v < ico.x.cols(); ++v) {
    const Eigen::Vector3d p = v == 0 ? Eigen::Vector3d(-1.5 * ico.x.col(0)) : ico.x.col(v);
    off << p.x() << " " << p.y() << " " << p.z() << "\n";
  }
  std::vector<Triangle> faces(ico.topology.triangles().rbegin(), ico.topology.triangles().rend());
  for (const Triangle& t : faces) off << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
  const std::string p = write("pierced.off", off.str());
  const std::string e = error_of([&] { read_surface(p); });
  const std::regex named(
      ": triangles ([0-9]+) \\(([0-9]+) ([0-9]+) ([0-9]+)\\) and ([0-9]+) "
      "\\(([0-9]+) ([0-9]+) ([0-9]+)\\) intersect");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(e, m, named)) << e;
  EXPECT_THAT(e,
              AllOf(StartsWith(p + ": triangles "), HasSubstr("the surface is self-intersecting")));
  for (int k : {1, 5}) {
    const Triangle& f = faces.at(std::stoi(m[k]));
    EXPECT_EQ((Triangle{std::stoi(m[k + 1]), std::stoi(m[k + 2]), std::stoi(m[k + 3])}), f) << e;
  }
  // The same file without the push reads fine.
  std::string text = off.str();
  const Eigen::Vector3d q = ico.x.col(0);
  std::ostringstream good_line, bad_line;
  bad_line << -1.5 * q.x() << " " << -1.5 * q.y() << " " << -1.5 * q.z() << "\n";
  good_line << q.x() << " " << q.y() << " " << q.z() << "\n";
  text.replace(text.find(bad_line.str()), bad_line.str().size(), good_line.str());
  EXPECT_NO_THROW(read_surface(write("ico.off", text)));
}

}  // namespace
}  // namespace erythro::mesh
