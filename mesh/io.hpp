#pragma once
// Mesh files: OFF, PLY, OBJ, STL and VTK (legacy .vtk and XML PolyData .vtp, for ParaView),
// read and written. Every reader error names the file and, where it applies, the line; every
// writer is atomic (temporary file + rename), so an interrupted run never leaves a half-written
// file.
#include <string>
#include <string_view>
#include <vector>

#include "mesh/surface.hpp"

namespace erythro::mesh {

// Indexed face list as read from a file, before topology validation.
struct FaceList {
  Points x;
  std::vector<Triangle> triangles;
};

// Readers parse and check syntax (counts, numbers, finite coordinates, triangles only).
FaceList read_off(const std::string& path);
FaceList read_ply(const std::string& path);  // ascii, binary_little_endian, binary_big_endian
// The same readers on a file's bytes (`text`); `source` names it in messages (fuzz/ uses these).
FaceList parse_off(std::string_view text, const std::string& source);
FaceList parse_ply(std::string_view text, const std::string& source);
// OBJ (Wavefront; v and f statements, f as i, i/j, i/j/k or i//k, negative indices relative) and
// STL (ASCII or binary), parsed by CGAL's readers (mesh/cgal_io.cpp). STL stores each triangle's
// own vertices: coincident ones (exactly equal coordinates) are merged into one.
FaceList read_obj(const std::string& path);
FaceList read_stl(const std::string& path);
FaceList parse_obj(std::string_view text, const std::string& source);
FaceList parse_stl(std::string_view text, const std::string& source);
// Legacy VTK (DataFile 2.0 to 5.1, ASCII or BINARY, DATASET POLYDATA) and XML PolyData (.vtp:
// ascii, inline binary, appended raw or base64; uncompressed): points and triangles, the rest
// skipped (mesh/vtk_io.cpp).
FaceList read_vtk(const std::string& path);
FaceList read_vtp(const std::string& path);
FaceList parse_vtk(std::string_view text, const std::string& source);
FaceList parse_vtp(std::string_view text, const std::string& source);
// The reader for a path's extension (case-insensitive): .off, .ply, .obj, .stl, .vtk or .vtp.
FaceList read_face_list(const std::string& path);
// What read_surface does after parsing: make_surface, then check_self_intersections
// (mesh/self_intersection.hpp) with the triangles in the file's order, so that its message
// names the file's faces. `source` names the file in messages (fuzz/ uses this too).
Surface validated_surface(FaceList faces, const std::string& source);
// read_face_list, then validated_surface.
Surface read_surface(const std::string& path);

void write_off(const std::string& path, const Surface& surface);
void write_ply(const std::string& path, const Surface& surface);  // binary little-endian
void write_obj(const std::string& path, const Surface& surface);  // v and f statements
// ASCII, coordinates printed to round trip: binary STL's float32 would round them.
void write_stl(const std::string& path, const Surface& surface);
void write_vtk(const std::string& path, const Surface& surface);  // legacy 4.2 ASCII POLYDATA
// Chooses by extension: .off, .ply, .obj, .stl, .vtk or .vtp (.vtp without fields).
void write_surface(const std::string& path, const Surface& surface);

// A named data array for VTK output: `components` values per vertex or per triangle.
struct Field {
  std::string name;
  int components = 1;          // 1 (scalar) or 3 (vector)
  std::vector<double> values;  // size components * count, vertex- or triangle-major
};

// Writes XML PolyData: points, triangles, per-vertex (`point_fields`) and per-triangle
// (`cell_fields`) arrays. Always adds the vertex degree ("degree") and the triangle area
// ("area_nm2"). Throws erythro::Error if a field has the wrong size.
void write_vtp(const std::string& path, const Surface& surface,
               const std::vector<Field>& point_fields = {},
               const std::vector<Field>& cell_fields = {});

}  // namespace erythro::mesh
